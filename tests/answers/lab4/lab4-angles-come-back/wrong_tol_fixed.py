"""Wrong: tol ignored, fixed at 1e-6."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    back = kin.ik(kin.fk(q)[:3, 3])
    diff = (back[:4] - q[:4] + 180) % 360 - 180
    return bool(np.all(np.abs(diff) <= 1e-6))
