"""Wrong: the kit's IK computes the answer."""
def ik_up(x, y, z):
    return kin.ik((x, y, z), lengths=arm.lengths)
