"""Right: three cases written out (before a, past b, in between with a cross product)."""
def point_segment_distance(p, a, b):
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))

    ab, ap, bp = b - a, p - a, p - b
    if ap @ ab <= 0:
        return float(np.linalg.norm(ap))
    if bp @ ab >= 0:
        return float(np.linalg.norm(bp))
    return float(np.linalg.norm(np.cross(ab, ap)) / np.linalg.norm(ab))
