"""Wrong: only the gripper's capsule."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    a, b, r = CAPSULES["gripper"]
    return min(pts[a][2], pts[b][2]) - r - CLEARANCE
