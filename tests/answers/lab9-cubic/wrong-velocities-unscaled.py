# in s = t/T the end slopes are v·T, not v: the velocities left per second
def cubic(q0, q1, T, t, v0=0.0, v1=0.0):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    v0, v1 = np.broadcast_to(v0, q0.shape), np.broadcast_to(v1, q0.shape)
    s = np.asarray(t, dtype=float)[..., None] / T
    d = q1 - q0
    return q0 + v0 * s + (3 * d - 2 * v0 - v1) * s**2 + (-2 * d + v0 + v1) * s**3
