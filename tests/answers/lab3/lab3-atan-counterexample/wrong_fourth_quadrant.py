"""Wrong: (100, -50), in front of the base, where atan(y/x) is right."""
def atan_counterexample():
    return (100, -50)
