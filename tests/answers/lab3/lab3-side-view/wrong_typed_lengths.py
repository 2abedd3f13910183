"""Wrong: the paper's lengths typed in, right only for the default arm."""
def side_view(w, z):
    h = z - 63
    k = math.hypot(w, h)
    alpha = math.degrees(math.atan2(h, w))
    beta = math.degrees(math.acos((145**2 + 170**2 - k**2) / (2 * 145 * 170)))
    gamma = math.degrees(math.acos((145**2 + k**2 - 170**2) / (2 * 145 * k)))
    return k, alpha, beta, gamma
