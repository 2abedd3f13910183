"""Right: the largest entry of R^T R - I and the determinant, by hand."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    err = np.max(np.abs(m.T @ m - np.identity(3)))
    d = np.linalg.det(m)
    if err > tol:
        return False
    return bool(d >= 1 - tol and d <= 1 + tol)
