"""Right: each partial product written out."""
def joint_points(q):
    A, B, C, D = links(q)
    o = np.array([0.0, 0, 0, 1])
    return np.array([[0.0, 0, 0], (A @ o)[:3], (A @ B @ o)[:3], (A @ B @ C @ o)[:3],
                     (A @ B @ C @ D @ o)[:3]])
