"""Wrong: the angles rounded to whole degrees."""
def ik_up(x, y, z):
    if not reachable(x, y, z):
        raise ValueError(f"({x}, {y}, {z}) is out of reach")
    k, alpha, beta, gamma = side_view(top_view(x, y), z)
    t2, t3 = 90 - alpha - gamma, 90 - beta
    return np.round(np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0]))
