"""Wrong: every y set to 0, right only when theta1 = 0."""
def joint_points(q):
    points, M = [np.zeros(3)], np.eye(4)
    for link in links(q):
        M = M @ link
        points.append(M[:3, 3] * [1, 0, 1])
    return np.array(points)
