"""Right: computed inline with numpy and a ValueError, a list."""
def ik_down(x, y, z):
    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4
    w = np.hypot(x, y) - a4
    k = np.hypot(w, z - a1)
    if not abs(a2 - a3) <= k <= a2 + a3:
        raise ValueError("unreachable")
    alpha = np.degrees(np.arctan2(z - a1, w))
    gamma = np.degrees(np.arccos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))
    beta = np.degrees(np.arccos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))
    t2, t3 = 90 - alpha + gamma, 90 + beta
    return [float(np.degrees(np.arctan2(y, x))), t2, t3, -t2 - t3, 0.0]
