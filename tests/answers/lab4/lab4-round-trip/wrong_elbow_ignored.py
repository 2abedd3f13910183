"""Wrong: elbow ignored, always the up branch."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    p = kin.fk(q)[:3, 3]
    back = kin.fk(ik(p))[:3, 3]
    return float(np.linalg.norm(back - p))
