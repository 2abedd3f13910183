"""Right: the product worked out by hand into one matrix."""
def shoulder_frame(theta1, theta2):
    c1, s1 = np.cos(np.radians(theta1)), np.sin(np.radians(theta1))
    c2, s2 = np.cos(np.radians(theta2)), np.sin(np.radians(theta2))
    return np.array([[c1 * c2, -s1, c1 * s2, 0.0], [s1 * c2, c1, s1 * s2, 0.0],
                     [-s2, 0.0, c2, 63.0], [0.0, 0.0, 0.0, 1.0]])
