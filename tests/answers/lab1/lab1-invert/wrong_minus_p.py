"""Wrong: the inverse's translation is -p, right only when R = I."""
def invert(m):
    m = np.asarray(m, dtype=float)

    R, p = m[:3, :3], m[:3, 3]
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R.T, -p
    return out
