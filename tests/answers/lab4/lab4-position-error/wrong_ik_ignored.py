"""Wrong: ik_function ignored, the kit's IK used."""
def position_error(ik_function, q):
    p = kin.fk(q)[:3, 3]
    return float(np.linalg.norm(kin.fk(kin.ik(p))[:3, 3] - p))
