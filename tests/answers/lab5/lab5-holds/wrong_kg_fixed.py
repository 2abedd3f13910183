"""Wrong: kg ignored, always 1 kg."""
def holds(q, kg):
    return bool(np.all(np.abs(statics.gravity_torque(arm, q, payload=1.0)) <= RATING))
