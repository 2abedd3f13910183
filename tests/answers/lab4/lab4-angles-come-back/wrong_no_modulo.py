"""Wrong: no modulo 360, -230 and 130 taken as different."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    back = kin.ik(kin.fk(q)[:3, 3])
    return bool(np.all(np.abs(back[:4] - q[:4]) <= tol))
