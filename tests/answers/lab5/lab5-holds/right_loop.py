"""Right: a loop over the joints' torques."""
def holds(q, kg):
    for t in statics.gravity_torque(arm, q, payload=kg):
        if abs(t) > RATING:
            return False
    return True
