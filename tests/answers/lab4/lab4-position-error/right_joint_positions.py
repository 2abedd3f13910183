"""Right: the tool from kin.joint_positions."""
def position_error(ik_function, q):
    p = kin.joint_positions(q)[-1]
    back = kin.joint_positions(ik_function(p))[-1]
    return float(np.sqrt(((back - p) ** 2).sum()))
