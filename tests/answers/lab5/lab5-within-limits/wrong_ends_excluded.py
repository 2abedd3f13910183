"""Wrong: strict inequalities, a joint exactly at its limit refused."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    lo, hi = arm.calibration.joint_min_deg, arm.calibration.joint_max_deg
    return bool(np.all((lo < q) & (q < hi)))
