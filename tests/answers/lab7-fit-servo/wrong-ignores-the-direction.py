def fit_servo(servo_deg, joint_deg):
    s, j = np.asarray(servo_deg, dtype=float), np.asarray(joint_deg, dtype=float)
    return float(np.mean(s - j)), 1
