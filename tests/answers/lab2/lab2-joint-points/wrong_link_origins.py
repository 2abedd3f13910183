"""Wrong: each link's own origin instead of the partial products'."""
def joint_points(q):
    return np.array([np.zeros(3), *(link[:3, 3] for link in links(q))])
