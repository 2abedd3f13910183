# the linear part in mm per radian: the π/180 forgotten
def geometric_jacobian(q, lengths=kin.PAPER_LENGTHS):
    z, p = kin.joint_axes(q, lengths)
    J = np.zeros((6, 5))
    for i in range(5):
        J[:3, i] = np.cross(z[i], p[4] - p[i])
        J[3:, i] = z[i]
    return J
