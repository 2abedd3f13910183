"""Wrong: the validator arm.check decides (it also tests collisions)."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    return bool(arm.check(q))
