"""Right: one pose at a time."""
def first_refused(q0, q1, n=200):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    for i in range(n + 1):
        s = i / n
        if not arm.check(q0 + s * (q1 - q0)):
            return s
    return None
