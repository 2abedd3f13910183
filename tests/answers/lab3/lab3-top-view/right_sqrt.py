"""Right: sqrt of the sum of squares."""
def top_view(x, y):
    return (x * x + y * y) ** 0.5 - arm.a4
