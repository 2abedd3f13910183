"""Wrong: the paper's atan(y/x) with a fix for x = 0 only, wrong behind the base."""
def theta1(x, y):
    if x == 0:
        return 90.0 if y > 0 else -90.0
    return math.degrees(math.atan(y / x))
