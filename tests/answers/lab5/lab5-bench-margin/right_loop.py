"""Right: a loop keeping the lowest margin."""
def bench_margin(q):
    pts = arm.joint_positions(q)  # base, shoulder, elbow, wrist, tool

    best = float("inf")
    for name in CAPSULES:
        a, b, r = CAPSULES[name]
        best = min(best, pts[a, 2] - r - CLEARANCE, pts[b, 2] - r - CLEARANCE)
    return best
