"""Wrong: works on the caller's q0 in place (np.asarray makes no copy)."""
def dls_ik(p, q0, lam=1.0, steps=100):
    q = np.asarray(q0, dtype=float)
    for _ in range(steps):
        e = np.asarray(p, dtype=float) - kin.fk(q)[:3, 3]
        J = jacobian(q)
        q[:4] += J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(3), e)
    return q
