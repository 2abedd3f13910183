"""Wrong: q0 and q1 swapped, right only at u = 1/2 or when q0 = q1."""
def eased(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)

    s = 3 * u**2 - 2 * u**3
    return q1 + (q0 - q1) * s
