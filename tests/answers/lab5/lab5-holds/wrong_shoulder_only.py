"""Wrong: only the shoulder checked."""
def holds(q, kg):
    return bool(abs(statics.gravity_torque(arm, q, payload=kg)[1]) <= RATING)
