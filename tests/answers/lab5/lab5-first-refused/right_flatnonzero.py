"""Right: np.flatnonzero of the refused flags."""
def first_refused(q0, q1, n=200):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    fractions = np.arange(n + 1) / n
    poses = (1 - fractions)[:, None] * q0 + fractions[:, None] * q1
    bad = np.flatnonzero(~np.asarray(arm.check(poses).ok))
    return float(fractions[bad[0]]) if bad.size else None
