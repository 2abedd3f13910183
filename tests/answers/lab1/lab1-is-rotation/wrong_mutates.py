"""Wrong: cleans tiny entries of the caller's matrix in place."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    m[np.abs(m) < tol] = 0.0
    orthonormal = np.allclose(m.T @ m, np.eye(3), atol=tol, rtol=0)
    return bool(orthonormal and abs(np.linalg.det(m) - 1.0) <= tol)
