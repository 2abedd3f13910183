"""Wrong: atan2(x, y), right only on the diagonal x = y."""
def theta1(x, y):
    return math.degrees(math.atan2(x, y))
