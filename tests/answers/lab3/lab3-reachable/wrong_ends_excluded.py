"""Wrong: strict inequalities, the ends of the range refused."""
def reachable(x, y, z):
    k = math.hypot(top_view(x, y), z - arm.a1)
    return abs(arm.a2 - arm.a3) < k < arm.a2 + arm.a3
