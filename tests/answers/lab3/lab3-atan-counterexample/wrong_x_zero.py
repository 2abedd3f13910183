"""Wrong: x = 0, which the exercise excludes."""
def atan_counterexample():
    return (0.0, 100.0)
