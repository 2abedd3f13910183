"""Wrong: the kit's torque function computes the answer (1 kg minus none at the shoulder)."""
def payload_lever_cm(q):
    t1 = statics.gravity_torque(arm, q, payload=1.0)
    t0 = statics.gravity_torque(arm, q, payload=0.0)
    return float(abs(t1[1] - t0[1]))
