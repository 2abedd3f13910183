"""Wrong: uses np.linalg.inv, which the exercise forbids."""
def invert(m):
    m = np.asarray(m, dtype=float)

    return np.linalg.inv(m)
