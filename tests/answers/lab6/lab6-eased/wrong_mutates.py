"""Wrong: moves the caller's q0 in place and returns it."""
def eased(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = 3 * u**2 - 2 * u**3
    q0 += (q1 - q0) * s
    return q0
