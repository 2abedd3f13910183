# roll and yaw returned in each other's place
def rpy_from_matrix(R):
    R = np.asarray(R, dtype=float)
    pitch = np.degrees(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    return float(np.degrees(np.arctan2(R[1, 0], R[0, 0]))), float(pitch), float(np.degrees(np.arctan2(R[2, 1], R[2, 2])))
