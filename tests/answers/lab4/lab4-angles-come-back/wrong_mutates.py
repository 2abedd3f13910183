"""Wrong: wraps the caller's angles in place."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    q[:] = (q + 180) % 360 - 180
    back = kin.ik(kin.fk(q)[:3, 3])
    diff = (back[:4] - q[:4] + 180) % 360 - 180
    return bool(np.all(np.abs(diff) <= tol))
