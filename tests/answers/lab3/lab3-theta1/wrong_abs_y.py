"""Wrong: |y|, right only for y >= 0."""
def theta1(x, y):
    return math.degrees(math.atan2(abs(y), x))
