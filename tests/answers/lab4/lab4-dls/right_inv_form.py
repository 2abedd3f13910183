"""Right: (J^T J + lam^2 I)^-1 J^T e, the same step in the other form."""
def dls_ik(p, q0, lam=1.0, steps=100):
    q = np.array(q0, dtype=float)

    p = np.asarray(p, dtype=float)
    for _ in range(int(steps)):
        J = jacobian(q)
        e = p - kin.fk(q)[:3, 3]
        q[:4] = q[:4] + np.linalg.solve(J.T @ J + lam * lam * np.eye(4), J.T @ e)
    return q
