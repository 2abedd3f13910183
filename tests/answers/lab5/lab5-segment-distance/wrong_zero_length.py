"""Wrong: divides by a segment's length, fails for a segment of length zero."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    def to_segment(p, e, f):
        ef = f - e
        t = np.clip((p - e) @ ef / (ef @ ef), 0.0, 1.0)
        return float(np.linalg.norm(p - e - t * ef))

    u, v, w = b - a, d - c, a - c
    A, B, C, D, E = u @ u, u @ v, v @ v, u @ w, v @ w
    best = min(to_segment(a, c, d), to_segment(b, c, d), to_segment(c, a, b), to_segment(d, a, b))
    den = A * C - B * B
    if den > 1e-12 * A * C:
        s, t = (B * E - C * D) / den, (A * E - B * D) / den
        if 0 <= s <= 1 and 0 <= t <= 1:
            best = min(best, float(np.linalg.norm(w + s * u - t * v)))
    return best
