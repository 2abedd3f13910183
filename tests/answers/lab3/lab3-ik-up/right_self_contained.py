"""Right: everything computed inline, returned as a list."""
def ik_up(x, y, z):
    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4
    w = math.sqrt(x * x + y * y) - a4
    k = math.sqrt(w * w + (z - a1) ** 2)
    if k > a2 + a3 or k < abs(a2 - a3):
        raise ValueError("the point is out of reach")
    alpha = math.degrees(math.atan2(z - a1, w))
    gamma = math.degrees(math.acos((a2 * a2 + k * k - a3 * a3) / (2 * a2 * k)))
    beta = math.degrees(math.acos((a2 * a2 + a3 * a3 - k * k) / (2 * a2 * a3)))
    t2 = 90 - alpha - gamma
    t3 = 90 - beta
    return [math.degrees(math.atan2(y, x)), t2, t3, -(t2 + t3), 0]
