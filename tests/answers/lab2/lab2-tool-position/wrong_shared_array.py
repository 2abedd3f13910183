"""Wrong: one module-level array is overwritten and returned on every call."""
_P = np.zeros(3)

def tool_position(q):
    M10, M21, M32, M43 = links(q)
    _P[:] = (M10 @ M21 @ M32 @ M43)[:3, 3]
    return _P
