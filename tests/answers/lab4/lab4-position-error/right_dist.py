"""Right: math.dist, p as a list."""
import math

def position_error(ik_function, q):
    p = list(kin.fk(q)[:3, 3])
    return math.dist(p, kin.fk(ik_function(p))[:3, 3])
