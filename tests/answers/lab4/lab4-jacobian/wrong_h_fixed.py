"""Wrong: h ignored, the step fixed at 1e-6."""
def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    J = np.zeros((3, 4))

    for i in range(4):
        d = np.zeros(5)
        d[i] = 1e-6
        J[:, i] = (kin.fk(q + d)[:3, 3] - kin.fk(q - d)[:3, 3]) / (2e-6)
    return J
