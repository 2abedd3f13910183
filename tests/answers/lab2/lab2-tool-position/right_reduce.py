"""Right: functools.reduce over the links, times the origin."""
import functools

def tool_position(q):
    M = functools.reduce(np.matmul, links(q))
    return (M @ np.array([0.0, 0.0, 0.0, 1.0]))[:3]
