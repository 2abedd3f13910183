"""Wrong: rounds the joint angles to whole degrees first."""
def tool_position(q):
    M10, M21, M32, M43 = links(np.round(np.asarray(q, dtype=float)))
    return (M10 @ M21 @ M32 @ M43)[:3, 3]
