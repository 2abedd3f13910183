"""Right: straight behind the base, as a numpy array."""
def atan_counterexample():
    return np.array([-120.5, 0.0])
