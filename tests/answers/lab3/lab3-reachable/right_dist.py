"""Right: math.dist, the bounds written as two tests."""
def reachable(x, y, z):
    k = math.dist((top_view(x, y), z), (0, arm.a1))
    if k > arm.a2 + arm.a3:
        return False
    return bool(k >= abs(arm.a3 - arm.a2))
