"""Wrong: alpha turns about y, right only when alpha = 0."""
def dh_link(theta, d, a, alpha):
    return kin.rot_z(theta) @ kin.trans(0, 0, d) @ kin.trans(a, 0, 0) @ kin.rot_y(alpha)

def fk_from_dh(q, table):
    M = np.eye(4)
    for theta, row in zip(q, table, strict=True):
        M = M @ dh_link(theta + row["offset"], row["d"], row["a"], row["alpha"])
    return M
