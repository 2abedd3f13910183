"""Right: plain math on tuples."""
import math

def point_segment_distance(p, a, b):
    ab = [float(b[i]) - float(a[i]) for i in range(3)]
    ap = [float(p[i]) - float(a[i]) for i in range(3)]
    L2 = sum(v * v for v in ab)
    t = 0.0 if L2 == 0 else min(1.0, max(0.0, sum(x * y for x, y in zip(ap, ab)) / L2))
    return math.sqrt(sum((ap[i] - t * ab[i]) ** 2 for i in range(3)))
