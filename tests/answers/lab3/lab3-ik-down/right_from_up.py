"""Right: mirrored from ik_up: theta2 + 2 gamma, theta3 + 2 beta - 180 (mod 360)."""
def ik_down(x, y, z):
    q = np.array(ik_up(x, y, z), dtype=float)
    k, alpha, beta, gamma = side_view(top_view(x, y), z)
    q[1] += 2 * gamma
    q[2] = 90 + beta - 360
    q[3] = -q[1] - q[2]
    return q
