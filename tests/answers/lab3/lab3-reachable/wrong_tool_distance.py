"""Wrong: the tool's distance instead of the wrist's (a4 not taken off)."""
def reachable(x, y, z):
    k = math.hypot(math.hypot(x, y), z - arm.a1)
    return abs(arm.a2 - arm.a3) <= k <= arm.a2 + arm.a3
