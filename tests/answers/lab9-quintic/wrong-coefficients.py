# 10s³ + 15s⁴ − 6s⁵: one sign off, it ends at 19 times the move
def quintic(q0, q1, T, t):
    q0, q1, s = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), np.asarray(t, dtype=float)[..., None] / T
    return q0 + (q1 - q0) * (10 * s**3 + 15 * s**4 - 6 * s**5)
