"""Wrong: the ik argument ignored, the kit's IK used."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    p = kin.fk(q)[:3, 3]
    back = kin.fk(kin.ik(p, elbow=elbow))[:3, 3]
    return float(np.linalg.norm(back - p))
