"""Right: q0 (1 - s) + q1 s."""
def eased(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = u * u * (3 - 2 * u)
    return q0 * (1 - s) + q1 * s
