"""Wrong: the kit's FK computes the answer."""
def tool_position(q):
    return kin.fk(q, arm.lengths)[:3, 3]
