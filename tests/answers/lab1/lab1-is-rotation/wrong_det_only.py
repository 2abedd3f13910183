"""Wrong: only det = +1 is checked, so a shear or a scaled matrix with det 1 passes."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    return bool(abs(np.linalg.det(m) - 1.0) <= tol)
