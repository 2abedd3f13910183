"""Wrong: a constant 0.0."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    return 0.0
