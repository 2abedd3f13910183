"""Right: a loop with math.remainder."""
def angles_come_back(q, tol=1e-6):
    q = np.asarray(q, dtype=float)

    import math
    back = kin.ik(kin.fk(q)[:3, 3])
    for i in range(4):
        if abs(math.remainder(back[i] - q[i], 360.0)) > tol:
            return False
    return True
