"""Wrong: a forward difference, right only for a tiny h."""
def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    J = np.zeros((3, 4))

    for i in range(4):
        d = np.zeros(5)
        d[i] = h
        J[:, i] = (kin.fk(q + d)[:3, 3] - kin.fk(q)[:3, 3]) / h
    return J
