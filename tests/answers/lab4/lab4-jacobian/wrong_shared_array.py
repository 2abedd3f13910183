"""Wrong: one module-level J returned on every call."""
_J = np.zeros((3, 4))

def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    for i in range(4):
        d = np.zeros(5)
        d[i] = h
        _J[:, i] = (kin.fk(q + d)[:3, 3] - kin.fk(q - d)[:3, 3]) / (2 * h)
    return _J
