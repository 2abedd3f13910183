"""Wrong: an integer matrix, so non-integer shifts are truncated."""
def trans(dx, dy, dz):
    m = np.eye(4, dtype=int)
    m[:3, 3] = dx, dy, dz
    return m
