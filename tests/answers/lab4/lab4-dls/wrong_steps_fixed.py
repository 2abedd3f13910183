"""Wrong: steps ignored, always 100."""
def dls_ik(p, q0, lam=1.0, steps=100):
    q = np.array(q0, dtype=float)

    for _ in range(100):
        e = np.asarray(p, dtype=float) - kin.fk(q)[:3, 3]
        J = jacobian(q)
        q[:4] += J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(3), e)
    return q
