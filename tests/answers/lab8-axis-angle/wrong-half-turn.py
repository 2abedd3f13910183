# acos of the trace and v / (2 sin θ): breaks down at a half turn, where sin θ = 0
def axis_angle_from_matrix(R):
    R = np.asarray(R, dtype=float)
    theta = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    if theta < 1e-9:
        return np.array([0.0, 0.0, 1.0]), 0.0
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return v / (2 * np.sin(theta)), float(np.degrees(theta))
