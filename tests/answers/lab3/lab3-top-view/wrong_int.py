"""Wrong: the distance truncated to whole mm."""
def top_view(x, y):
    return int(math.hypot(x, y)) - arm.a4
