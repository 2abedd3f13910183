"""Wrong: asks the kit's IK whether it reaches."""
def reachable(x, y, z):
    try:
        kin.ik((x, y, z), lengths=arm.lengths)
    except Unreachable:
        return False
    return True
