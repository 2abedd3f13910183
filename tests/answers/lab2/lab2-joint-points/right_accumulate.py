"""Right: itertools.accumulate of the links."""
import itertools

def joint_points(q):
    frames = itertools.accumulate(links(q), np.matmul)
    return np.vstack([np.zeros(3)] + [F[:3, 3] for F in frames])
