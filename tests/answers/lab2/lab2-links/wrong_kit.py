"""Wrong: the kit's link_matrices compute the answer."""
def links(q):
    return kin.link_matrices(q, arm.lengths)
