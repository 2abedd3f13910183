"""Right: golden-section search over s of the exact point-to-segment distance (convex in s)."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    def to_segment(p):
        ef = d - c
        L2 = ef @ ef
        t = 0.0 if L2 == 0 else min(1.0, max(0.0, (p - c) @ ef / L2))
        return float(np.linalg.norm(p - c - t * ef))

    lo, hi = 0.0, 1.0
    g = (5 ** 0.5 - 1) / 2
    for _ in range(120):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if to_segment(a + m1 * (b - a)) <= to_segment(a + m2 * (b - a)):
            hi = m2
        else:
            lo = m1
    return min(to_segment(a + 0.5 * (lo + hi) * (b - a)), to_segment(a), to_segment(b))
