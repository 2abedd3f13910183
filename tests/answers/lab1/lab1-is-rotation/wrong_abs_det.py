"""Wrong: |det| = 1 accepted, so mirrors pass."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    orthonormal = np.allclose(m.T @ m, np.eye(3), atol=tol, rtol=0)
    return bool(orthonormal and abs(abs(np.linalg.det(m)) - 1.0) <= tol)
