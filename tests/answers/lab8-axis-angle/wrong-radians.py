# the angle in radians
def axis_angle_from_matrix(R):
    R = np.asarray(R, dtype=float)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = (np.trace(R) - 1) / 2
    theta = np.arctan2(np.linalg.norm(v) / 2, c)
    if np.linalg.norm(v) < 1e-9 and c > 0:
        return np.array([0.0, 0.0, 1.0]), 0.0
    if c > -0.5:
        return v / np.linalg.norm(v), float(theta)
    B = (R + R.T) / 2 - c * np.eye(3)
    k = B[:, np.argmax(np.diag(B))]
    k = k / np.linalg.norm(k)
    return (k if k @ v >= 0 else -k), float(theta)
