"""Wrong: in the x-z plane only, y ignored."""
def point_segment_distance(p, a, b):
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))

    p, a, b = p[[0, 2]], a[[0, 2]], b[[0, 2]]
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))
