"""Wrong: signed torques, a large negative torque passes."""
def holds(q, kg):
    return bool(np.all(statics.gravity_torque(arm, q, payload=kg) <= RATING))
