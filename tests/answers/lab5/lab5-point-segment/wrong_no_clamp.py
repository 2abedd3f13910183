"""Wrong: distance to the infinite line, right only when the foot is inside the segment."""
def point_segment_distance(p, a, b):
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))

    ab = b - a
    t = np.dot(p - a, ab) / np.dot(ab, ab)
    return float(np.linalg.norm(p - (a + t * ab)))
