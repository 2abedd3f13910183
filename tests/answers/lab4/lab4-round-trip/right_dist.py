"""Right: math.dist of the two points."""
import math

def round_trip_mm(q, elbow="up", ik=kin.ik):
    p = kin.fk(q)[:3, 3]
    q_back = ik(p, elbow=elbow)
    return math.dist(p, kin.fk(q_back)[:3, 3])
