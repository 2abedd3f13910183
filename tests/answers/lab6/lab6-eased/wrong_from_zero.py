"""Wrong: q1 * s, right only when the move starts at q0 = 0."""
def eased(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = 3 * u**2 - 2 * u**3
    return q1 * s
