"""Right: q equals its clipped copy."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    c = arm.calibration
    return bool(np.array_equal(np.clip(q, c.joint_min_deg, c.joint_max_deg), q))
