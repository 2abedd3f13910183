"""Right: numpy functions, returned as a list."""
def side_view(w, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    k = np.hypot(w, z - a1)
    alpha = np.degrees(np.arctan2(z - a1, w))
    beta = np.degrees(np.arccos((a2 * a2 + a3 * a3 - k * k) / (2 * a2 * a3)))
    gamma = np.degrees(np.arccos((a2 * a2 + k * k - a3 * a3) / (2 * a2 * k)))
    return [k, alpha, beta, gamma]
