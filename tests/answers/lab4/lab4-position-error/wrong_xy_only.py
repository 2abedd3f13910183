"""Wrong: z ignored, only the x-y distance."""
def position_error(ik_function, q):
    p = kin.fk(q)[:3, 3]
    return float(np.linalg.norm(kin.fk(ik_function(p))[:2, 3] - p[:2]))
