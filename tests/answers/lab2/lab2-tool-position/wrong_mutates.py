"""Wrong: zeroes theta5 of the caller's array in place (it does not move the point)."""
def tool_position(q):
    q = np.asarray(q, dtype=float)
    q[4] = 0.0
    M10, M21, M32, M43 = links(q)
    return (M10 @ M21 @ M32 @ M43)[:3, 3]
