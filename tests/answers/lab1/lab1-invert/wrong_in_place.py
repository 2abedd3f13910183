"""Wrong: overwrites the caller's matrix with its inverse and returns it."""
def invert(m):
    m = np.asarray(m, dtype=float)

    R, p = m[:3, :3].copy(), m[:3, 3].copy()
    m[:3, :3] = R.T
    m[:3, 3] = -R.T @ p
    return m
