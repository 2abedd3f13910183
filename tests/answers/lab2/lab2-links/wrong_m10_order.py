"""Wrong: M10 = T Ry Rz, right only when theta1 or theta2 is 0."""
def links(q):
    t1, t2, t3, t4, t5 = q
    M10 = kin.trans(0, 0, arm.a1) @ kin.rot_y(t2) @ kin.rot_z(t1)
    M21 = kin.trans(0, 0, arm.a2) @ kin.rot_y(90 + t3)
    M32 = kin.trans(0, 0, arm.a3) @ kin.rot_y(t4)
    M43 = kin.trans(0, 0, arm.a4) @ kin.rot_z(t5)
    return M10, M21, M32, M43
