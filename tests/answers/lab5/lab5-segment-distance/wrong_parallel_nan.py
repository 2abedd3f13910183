"""Wrong: the textbook formula without the parallel guard (NaN for parallel segments)."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    u, v, w = b - a, d - c, a - c
    A, B, C, D, E = u @ u, u @ v, v @ v, u @ w, v @ w
    with np.errstate(all="ignore"):
        den = A * C - B * B
        s = np.clip((B * E - C * D) / den, 0, 1)
        t = np.clip((B * s + E) / C, 0, 1)
        s = np.clip((B * t - D) / A, 0, 1)
    return float(np.linalg.norm(w + s * u - t * v))
