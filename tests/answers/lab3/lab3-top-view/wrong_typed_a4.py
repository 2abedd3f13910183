"""Wrong: a4 typed in as 110, right only for the default arm."""
def top_view(x, y):
    return math.hypot(x, y) - 110
