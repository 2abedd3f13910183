"""Wrong: the paper's lengths typed in, right only for the default arm."""
def links(q):
    t1, t2, t3, t4, t5 = q
    M10 = kin.trans(0, 0, 63) @ kin.rot_z(t1) @ kin.rot_y(t2)
    M21 = kin.trans(0, 0, 145) @ kin.rot_y(90 + t3)
    M32 = kin.trans(0, 0, 170) @ kin.rot_y(t4)
    M43 = kin.trans(0, 0, 110) @ kin.rot_z(t5)
    return M10, M21, M32, M43
