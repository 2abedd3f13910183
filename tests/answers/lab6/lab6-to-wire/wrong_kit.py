"""Wrong: the protocol's joints_to_wire computes the answer."""
def to_wire(q):
    return P.joints_to_wire(q)
