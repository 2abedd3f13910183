"""Wrong: only the outer bound, points too close to the shoulder pass."""
def reachable(x, y, z):
    k = math.hypot(top_view(x, y), z - arm.a1)
    return k <= arm.a2 + arm.a3
