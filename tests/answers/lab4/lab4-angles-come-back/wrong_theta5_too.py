"""Wrong: compares theta5 too, right only when theta5 = 0."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    back = kin.ik(kin.fk(q)[:3, 3])
    diff = (back - q + 180) % 360 - 180
    return bool(np.all(np.abs(diff) <= tol))
