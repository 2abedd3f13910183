# 3s² + 2s³ instead of 3s² − 2s³: overshoots to 5 times the move
def cubic(q0, q1, T, t, v0=0.0, v1=0.0):
    q0, q1, s = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), np.asarray(t, dtype=float)[..., None] / T
    return q0 + (q1 - q0) * (3 * s**2 + 2 * s**3)
