"""Wrong: returns the kit's translation."""
def trans(dx, dy, dz):
    return kin.trans(dx, dy, dz)
