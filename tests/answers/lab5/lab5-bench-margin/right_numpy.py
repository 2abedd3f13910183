"""Right: numpy over the capsule table."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    ends = np.array([[a, b] for a, b, _ in CAPSULES.values()])
    radii = np.array([r for _, _, r in CAPSULES.values()])
    return float(np.min(pts[ends, 2].min(axis=1) - radii) - CLEARANCE)
