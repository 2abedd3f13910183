"""Wrong: the angles rounded to whole degrees."""
def side_view(w, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    h = z - a1
    k = math.hypot(w, h)
    alpha = round(math.degrees(math.atan2(h, w)))
    beta = round(math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3))))
    gamma = round(math.degrees(math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k))))
    return k, alpha, beta, gamma
