"""Right: a list of the four built in a loop, returned as a tuple."""
def links(q):
    t1, t2, t3, t4, t5 = q
    a = (arm.a1, arm.a2, arm.a3, arm.a4)
    turns = (kin.rot_z(t1) @ kin.rot_y(t2), kin.rot_y(90 + t3), kin.rot_y(t4), kin.rot_z(t5))
    return tuple(kin.trans(0, 0, ai) @ r for ai, r in zip(a, turns))
