# the cubic: the accelerations at the ends are not zero
def quintic(q0, q1, T, t):
    q0, q1, s = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), np.asarray(t, dtype=float)[..., None] / T
    return q0 + (q1 - q0) * (3 * s**2 - 2 * s**3)
