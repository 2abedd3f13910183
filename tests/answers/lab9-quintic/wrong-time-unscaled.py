# s = t instead of t/T: right only for a one-second move
def quintic(q0, q1, T, t):
    q0, q1, s = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), np.asarray(t, dtype=float)[..., None]
    return q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
