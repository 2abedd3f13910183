# per radian, but left in mm: kgf·mm, ten times too large
def joint_torques(q, force):
    return (kin.jacobian(q)[:3] * 180 / np.pi).T @ np.asarray(force, dtype=float)
