"""Right: raises Unreachable (a ValueError), clips rounding at the ends."""
def ik_up(x, y, z):
    w = top_view(x, y)
    k = math.hypot(w, z - arm.a1)
    if not abs(arm.a2 - arm.a3) - 1e-12 <= k <= arm.a2 + arm.a3 + 1e-12:
        raise Unreachable(f"k = {k:.1f} mm is out of reach")
    a2, a3 = arm.a2, arm.a3
    cb = min(1.0, max(-1.0, (a2**2 + a3**2 - k**2) / (2 * a2 * a3)))
    cg = min(1.0, max(-1.0, (a2**2 + k**2 - a3**2) / (2 * a2 * k)))
    t2 = 90 - math.degrees(math.atan2(z - arm.a1, w)) - math.degrees(math.acos(cg))
    t3 = 90 - math.degrees(math.acos(cb))
    return np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0])
