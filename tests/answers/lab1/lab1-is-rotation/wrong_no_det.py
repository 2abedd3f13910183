"""Wrong: only orthonormality is checked, so a mirror passes."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    return bool(np.allclose(m.T @ m, np.eye(3), atol=tol, rtol=0))
