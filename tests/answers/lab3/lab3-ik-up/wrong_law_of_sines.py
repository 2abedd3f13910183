"""Wrong: gamma by the law of sines, right only when gamma is acute."""
def ik_up(x, y, z):
    if not reachable(x, y, z):
        raise ValueError(f"({x}, {y}, {z}) is out of reach")
    k, alpha, beta, _ = side_view(top_view(x, y), z)
    gamma = math.degrees(math.asin(arm.a3 * math.sin(math.radians(beta)) / k))
    t2, t3 = 90 - alpha - gamma, 90 - beta
    return np.array([theta1(x, y), t2, t3, -t2 - t3, 0.0])
