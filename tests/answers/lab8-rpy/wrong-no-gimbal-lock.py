# the general formulas everywhere: at pitch ±90° atan2(0, 0) loses yaw − roll
def rpy_from_matrix(R):
    R = np.asarray(R, dtype=float)
    pitch = np.degrees(np.arcsin(np.clip(-R[2, 0], -1, 1)))
    return float(np.degrees(np.arctan2(R[2, 1], R[2, 2]))), float(pitch), float(np.degrees(np.arctan2(R[1, 0], R[0, 0])))
