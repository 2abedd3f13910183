"""Right: a point behind-right, as a list."""
def atan_counterexample():
    return [-3, -4]
