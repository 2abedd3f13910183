"""Wrong: one module-level (5, 3) array returned on every call."""
_PTS = np.zeros((5, 3))

def joint_points(q):
    M = np.eye(4)
    for i, link in enumerate(links(q), start=1):
        M = M @ link
        _PTS[i] = M[:3, 3]
    return _PTS
