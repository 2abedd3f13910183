"""Right in effect (reclassified after reading statics: gravity_torque returns magnitudes, never negative): no abs."""
def holds(q, kg):
    return bool(np.all(statics.gravity_torque(arm, q, payload=kg) <= RATING))
