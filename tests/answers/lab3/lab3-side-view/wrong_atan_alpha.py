"""Wrong: alpha = atan(h/w), wrong for a wrist behind the shoulder (w < 0)."""
def side_view(w, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    h = z - a1
    k = math.hypot(w, h)
    alpha = math.degrees(math.atan(h / w)) if w != 0 else math.copysign(90.0, h)
    beta = math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))
    gamma = math.degrees(math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))
    return k, alpha, beta, gamma
