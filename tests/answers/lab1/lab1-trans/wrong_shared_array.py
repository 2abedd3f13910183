"""Wrong: one module-level matrix is filled and returned on every call."""
_T = np.eye(4)

def trans(dx, dy, dz):
    _T[:3, 3] = dx, dy, dz
    return _T
