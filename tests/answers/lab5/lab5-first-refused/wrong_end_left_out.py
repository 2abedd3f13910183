"""Wrong: n poses instead of n + 1, the end pose never checked."""
def first_refused(q0, q1, n=200):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = np.arange(n) / n
    ok = arm.check(q0 + s[:, None] * (q1 - q0)).ok
    return None if ok.all() else float(s[np.argmin(ok)])
