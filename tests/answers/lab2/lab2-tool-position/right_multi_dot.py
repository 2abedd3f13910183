"""Right: np.linalg.multi_dot, as a list converted to an array."""
def tool_position(q):
    M = np.linalg.multi_dot(list(links(q)))
    return np.array([M[0, 3], M[1, 3], M[2, 3]])
