"""Right: each angle as atan2(sqrt(1 - c^2), c) of its cosine."""
def side_view(w, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    h = z - a1
    k = math.sqrt(w * w + h * h)

    def angle(c):
        return math.degrees(math.atan2(math.sqrt(max(0.0, 1 - c * c)), c))

    return (k, math.degrees(math.atan2(h, w)), angle((a2**2 + a3**2 - k**2) / (2 * a2 * a3)),
            angle((a2**2 + k**2 - a3**2) / (2 * a2 * k)))
