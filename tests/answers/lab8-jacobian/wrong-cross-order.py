# (p_tool − p_i) × z_i: the cross product the wrong way round
def geometric_jacobian(q, lengths=kin.PAPER_LENGTHS):
    z, p = kin.joint_axes(q, lengths)
    J = np.zeros((6, 5))
    for i in range(5):
        J[:3, i] = np.cross(p[4] - p[i], z[i]) * np.pi / 180
        J[3:, i] = z[i]
    return J
