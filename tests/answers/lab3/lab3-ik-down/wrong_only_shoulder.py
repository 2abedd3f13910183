"""Wrong: only theta2 mirrored, theta3 left as elbow up."""
def ik_down(x, y, z):
    if not reachable(x, y, z):
        raise ValueError(f"({x}, {y}, {z}) is out of reach")
    k, alpha, beta, gamma = side_view(top_view(x, y), z)
    t2, t3 = 90 - alpha + gamma, 90 - beta
    return np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0])
