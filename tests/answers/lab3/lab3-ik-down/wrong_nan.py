"""Wrong: no reachability test, NaN out of reach."""
def ik_down(x, y, z):
    a1, a2, a3 = arm.a1, arm.a2, arm.a3
    w, h = np.hypot(x, y) - arm.a4, z - a1
    k = np.hypot(w, h)
    alpha = np.degrees(np.arctan2(h, w))
    beta = np.degrees(np.arccos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))
    gamma = np.degrees(np.arccos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))
    t2, t3 = 90 - alpha + gamma, 90 + beta
    return np.array([np.degrees(np.arctan2(y, x)), t2, t3, -t2 - t3, 0.0])
