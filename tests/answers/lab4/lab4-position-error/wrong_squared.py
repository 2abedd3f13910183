"""Wrong: the squared distance."""
def position_error(ik_function, q):
    p = kin.fk(q)[:3, 3]
    return float(np.sum((kin.fk(ik_function(p))[:3, 3] - p) ** 2))
