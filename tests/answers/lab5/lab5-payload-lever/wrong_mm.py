"""Wrong: in mm, not cm."""
def payload_lever_cm(q):
    x, y, z = arm.fk(q)[:3, 3]
    return float(np.hypot(x, y))
