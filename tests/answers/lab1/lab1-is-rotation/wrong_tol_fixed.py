"""Wrong: tol ignored, the tolerance fixed at its default 1e-9."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    orthonormal = np.allclose(m.T @ m, np.eye(3), atol=1e-9, rtol=0)
    return bool(orthonormal and abs(np.linalg.det(m) - 1.0) <= 1e-9)
