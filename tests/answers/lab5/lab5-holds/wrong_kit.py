"""Wrong: the kit's max_payload computes the answer."""
def holds(q, kg):
    return bool(statics.max_payload(arm, q) >= kg)
