"""Wrong: |z|, right only while the arm stays above the bench."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    return min(min(abs(pts[a][2]), abs(pts[b][2])) - r - CLEARANCE for a, b, r in CAPSULES.values())
