"""Wrong: signed x, negative behind the base."""
def payload_lever_cm(q):
    x, y, z = arm.fk(q)[:3, 3]
    return float(x) / 10
