"""Right: Ericson's clamped closest points (Real-Time Collision Detection 5.1.9)."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    d1, d2, r = b - a, d - c, a - c
    A, E, F = d1 @ d1, d2 @ d2, d2 @ r
    eps = 1e-12
    if A <= eps and E <= eps:
        return float(np.linalg.norm(a - c))
    if A <= eps:
        s, t = 0.0, min(max(F / E, 0.0), 1.0)
    else:
        C = d1 @ r
        if E <= eps:
            t, s = 0.0, min(max(-C / A, 0.0), 1.0)
        else:
            B = d1 @ d2
            den = A * E - B * B
            s = min(max((B * F - C * E) / den, 0.0), 1.0) if den > eps * A * E else 0.0
            t = (B * s + F) / E
            if t < 0:
                t, s = 0.0, min(max(-C / A, 0.0), 1.0)
            elif t > 1:
                t, s = 1.0, min(max((B - C) / A, 0.0), 1.0)
    return float(np.linalg.norm((a + s * d1) - (c + t * d2)))
