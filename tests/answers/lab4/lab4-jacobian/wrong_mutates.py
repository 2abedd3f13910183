"""Wrong: steps the caller's q in place and never restores it."""
def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    J = np.zeros((3, 4))

    for i in range(4):
        q[i] += h
        plus = kin.fk(q)[:3, 3]
        q[i] -= 2 * h
        minus = kin.fk(q)[:3, 3]
        J[:, i] = (plus - minus) / (2 * h)
    return J
