"""Wrong: Rx(alpha) applied before T(0, 0, d), right only when d = 0 or alpha = 0."""
def dh_link(theta, d, a, alpha):
    return kin.rot_z(theta) @ kin.rot_x(alpha) @ kin.trans(0, 0, d) @ kin.trans(a, 0, 0)

def fk_from_dh(q, table):
    M = np.eye(4)
    for theta, row in zip(q, table, strict=True):
        M = M @ dh_link(theta + row["offset"], row["d"], row["a"], row["alpha"])
    return M
