"""Right: copies of q for each side."""
def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    J = np.zeros((3, 4))

    for i in range(4):
        qp, qm = q.copy(), q.copy()
        qp[i] += h
        qm[i] -= h
        J[:, i] = (kin.joint_positions(qp)[-1] - kin.joint_positions(qm)[-1]) / (2 * h)
    return J
