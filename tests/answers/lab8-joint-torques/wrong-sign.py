# the torque the load puts on the joints, not the one that balances it
def joint_torques(q, force):
    return -(kin.jacobian(q)[:3] * 18 / np.pi).T @ np.asarray(force, dtype=float)
