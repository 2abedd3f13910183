"""Right: a loop over the joints."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    cal = arm.calibration
    for i in range(5):
        if not cal.joint_min_deg[i] <= q[i] <= cal.joint_max_deg[i]:
            return False
    return True
