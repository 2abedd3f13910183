"""Wrong: (100, 100), where atan(y/x) is right."""
def atan_counterexample():
    return (100.0, 100.0)
