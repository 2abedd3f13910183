"""Right: kin.wrap180 and np.allclose with atol = tol."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    back = kin.ik(kin.fk(q)[:3, 3])
    return bool(np.allclose(kin.wrap180(back[:4] - q[:4]), 0.0, atol=tol, rtol=0))
