"""Wrong: the gripper joint never checked."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    lo, hi = arm.calibration.joint_min_deg, arm.calibration.joint_max_deg
    return bool(np.all((lo[:4] <= q[:4]) & (q[:4] <= hi[:4])))
