"""Wrong: the kit's IK computes the answer."""
def ik_down(x, y, z):
    return kin.ik((x, y, z), elbow="down", lengths=arm.lengths)
