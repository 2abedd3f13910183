"""Wrong: rounded to whole degrees."""
def theta1(x, y):
    return round(math.degrees(math.atan2(y, x)))
