"""Wrong: compares with the stall torque 8.5, not the holding limit."""
def holds(q, kg):
    return bool(np.all(np.abs(statics.gravity_torque(arm, q, payload=kg)) <= 8.5))
