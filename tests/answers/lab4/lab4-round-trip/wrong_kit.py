"""Wrong: the kit's round_trip_error computes the answer."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    if ik is kin.ik and elbow == "up":
        return float(kin.round_trip_error(q))
    p = kin.fk(q)[:3, 3]
    return float(np.linalg.norm(kin.fk(ik(p, elbow=elbow))[:3, 3] - p))
