"""Wrong: x - a4 when y = 0 keeps the sign, hypot otherwise."""
def top_view(x, y):
    if y == 0:
        return x - arm.a4
    return math.hypot(x, y) - arm.a4
