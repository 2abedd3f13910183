"""Right: compares squared distances, a numpy bool."""
def reachable(x, y, z):
    w = np.hypot(x, y) - arm.a4
    k2 = w * w + (z - arm.a1) ** 2
    return (arm.a2 - arm.a3) ** 2 <= k2 <= (arm.a2 + arm.a3) ** 2
