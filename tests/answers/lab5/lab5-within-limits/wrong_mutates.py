"""Wrong: clips the caller's angles in place before comparing."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    lo, hi = arm.calibration.joint_min_deg, arm.calibration.joint_max_deg
    inside = bool(np.all((lo <= q) & (q <= hi)))
    np.clip(q, lo, hi, out=q)
    return inside
