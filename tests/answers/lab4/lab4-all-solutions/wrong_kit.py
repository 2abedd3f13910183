"""Wrong: the kit's ik_all computes the answer."""
def all_solutions(p):
    found = []
    found.extend(kin.ik_all(p))
    return found
