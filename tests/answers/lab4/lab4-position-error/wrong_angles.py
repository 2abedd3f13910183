"""Wrong: the distance between the angles instead of the points."""
def position_error(ik_function, q):
    p = kin.fk(q)[:3, 3]
    return float(np.linalg.norm(np.asarray(ik_function(p))[:4] - np.asarray(q)[:4]))
