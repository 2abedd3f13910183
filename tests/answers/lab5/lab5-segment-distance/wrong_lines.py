"""Wrong: the distance between the infinite lines, right only when the closest points are inside both."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    u, v, w = b - a, d - c, a - c
    n = np.cross(u, v)
    if n @ n < 1e-12:
        return float(np.linalg.norm(np.cross(w, u)) / np.linalg.norm(u))
    return float(abs(w @ n) / np.linalg.norm(n))
