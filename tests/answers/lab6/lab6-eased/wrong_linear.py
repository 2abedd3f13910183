"""Wrong: linear in u, right only at u = 0, 1/2 and 1."""
def eased(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    return q0 + (q1 - q0) * u
