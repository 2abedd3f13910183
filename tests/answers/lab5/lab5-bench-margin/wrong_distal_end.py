"""Wrong: only each capsule's far end, right when the far end is the lower one."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    return min(pts[b][2] - r - CLEARANCE for a, b, r in CAPSULES.values())
