# the skew part read the other way: the axis comes out reversed
def axis_angle_from_matrix(R):
    R = np.asarray(R, dtype=float)
    v = np.array([R[1, 2] - R[2, 1], R[2, 0] - R[0, 2], R[0, 1] - R[1, 0]])
    theta = np.degrees(np.arctan2(np.linalg.norm(v) / 2, (np.trace(R) - 1) / 2))
    if np.linalg.norm(v) < 1e-12:
        return np.array([0.0, 0.0, 1.0]), float(theta)
    return v / np.linalg.norm(v), float(theta)
