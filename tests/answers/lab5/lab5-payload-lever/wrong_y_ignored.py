"""Wrong: |x| only, right when theta1 = 0."""
def payload_lever_cm(q):
    x, y, z = arm.fk(q)[:3, 3]
    return float(abs(x)) / 10
