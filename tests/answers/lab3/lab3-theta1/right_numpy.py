"""Right: np.arctan2 and np.degrees, a numpy float."""
def theta1(x, y):
    return np.degrees(np.arctan2(y, x))
