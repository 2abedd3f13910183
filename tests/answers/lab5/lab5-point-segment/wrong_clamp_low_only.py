"""Wrong: clamped at a but not at b."""
def point_segment_distance(p, a, b):
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))

    ab = b - a
    t = max(0.0, np.dot(p - a, ab) / np.dot(ab, ab))
    return float(np.linalg.norm(p - (a + t * ab)))
