"""Right: the largest magnitude against the limit, a numpy bool."""
def holds(q, kg):
    return np.max(np.abs(statics.gravity_torque(arm, q, payload=float(kg)))) <= RATING
