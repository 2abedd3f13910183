"""Wrong: the squared distance, right only when the error is 0."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    p = kin.fk(q)[:3, 3]
    back = kin.fk(ik(p, elbow=elbow))[:3, 3]
    return float(np.sum((back - p) ** 2))
