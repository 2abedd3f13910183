def fit_servo(servo_deg, joint_deg):
    s, j = np.asarray(servo_deg, dtype=float), np.asarray(joint_deg, dtype=float)
    slope = np.polyfit(s, j, 1)[0]
    if not 0.8 <= abs(slope) <= 1.2:
        raise ValueError("slope")
    d = 1 if slope > 0 else -1
    mid = len(s) // 2
    return float(s[mid] - d * j[mid]), d
