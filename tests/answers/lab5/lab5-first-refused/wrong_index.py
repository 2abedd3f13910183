"""Wrong: returns the index of the pose instead of the fraction."""
def first_refused(q0, q1, n=200):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = np.linspace(0.0, 1.0, n + 1)
    ok = arm.check(q0 + s[:, None] * (q1 - q0)).ok
    return None if ok.all() else int(np.argmin(ok))
