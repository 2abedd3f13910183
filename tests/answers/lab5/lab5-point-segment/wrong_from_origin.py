"""Wrong: the segment taken to start at the origin."""
def point_segment_distance(p, a, b):
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))

    t = np.clip(np.dot(p, b) / np.dot(b, b), 0.0, 1.0)
    return float(np.linalg.norm(p - t * b))
