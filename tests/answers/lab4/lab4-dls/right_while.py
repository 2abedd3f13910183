"""Right: a while loop and np.linalg.inv."""
def dls_ik(p, q0, lam=1.0, steps=100):
    q = np.asarray(q0, dtype=float).copy()
    n = 0
    while n < steps:
        J = jacobian(q)
        e = np.asarray(p, dtype=float) - kin.fk(q)[:3, 3]
        q[:4] += J.T @ np.linalg.inv(J @ J.T + (lam**2) * np.identity(3)) @ e
        n += 1
    return q
