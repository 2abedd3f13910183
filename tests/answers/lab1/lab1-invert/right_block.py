"""Right: np.block of R^T and -R^T p."""
def invert(m):
    m = np.asarray(m, dtype=float)

    Rt = m[:3, :3].T
    return np.block([[Rt, (-Rt @ m[:3, 3]).reshape(3, 1)], [np.array([[0.0, 0.0, 0.0, 1.0]])]])
