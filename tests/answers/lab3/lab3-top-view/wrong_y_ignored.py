"""Wrong: |x| - a4, right only when y = 0."""
def top_view(x, y):
    return abs(x) - arm.a4
