"""Wrong: checks only the two ends (the paper's mistake)."""
def first_refused(q0, q1, n=200):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    if not arm.check(q0):
        return 0.0
    if not arm.check(q1):
        return 1.0
    return None
