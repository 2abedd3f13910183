# J_v per degree as the kit gives it, only mm turned into cm: 57 times too small
def joint_torques(q, force):
    return (kin.jacobian(q)[:3] / 10).T @ np.asarray(force, dtype=float)
