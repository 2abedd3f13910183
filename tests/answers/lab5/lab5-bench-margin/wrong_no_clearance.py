"""Wrong: the clearance left out."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    return min(min(pts[a][2], pts[b][2]) - r for a, b, r in CAPSULES.values())
