"""Wrong: R instead of R^T, right only for symmetric rotations (0 or 180 degrees)."""
def invert(m):
    m = np.asarray(m, dtype=float)

    R, p = m[:3, :3], m[:3, 3]
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = R, -R @ p
    return out
