def fit_servo(servo_deg, joint_deg):
    s, j = np.asarray(servo_deg, dtype=float), np.asarray(joint_deg, dtype=float)
    d = 1 if np.polyfit(s, j, 1)[0] > 0 else -1
    return float(np.mean(s - d * j)), d
