"""Wrong: gamma by the law of sines, right only when gamma is acute."""
def side_view(w, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    h = z - a1
    k = math.hypot(w, h)
    alpha = math.degrees(math.atan2(h, w))
    beta = math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))
    gamma = math.degrees(math.asin(a3 * math.sin(math.radians(beta)) / k))
    return k, alpha, beta, gamma
