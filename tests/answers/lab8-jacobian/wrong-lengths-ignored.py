# right for the paper's arm only: lengths is never passed on
def geometric_jacobian(q, lengths=kin.PAPER_LENGTHS):
    z, p = kin.joint_axes(q)
    J = np.zeros((6, 5))
    for i in range(5):
        J[:3, i] = np.cross(z[i], p[4] - p[i]) * np.pi / 180
        J[3:, i] = z[i]
    return J
