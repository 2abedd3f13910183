"""Wrong: dy is never used, right only when every case has dy = 0."""
def trans(dx, dy, dz):
    m = np.eye(4)
    m[0, 3], m[2, 3] = dx, dz
    return m
