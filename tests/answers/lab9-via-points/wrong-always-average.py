# the average of the two slopes even where the joint turns back: it overshoots the via point
def via_velocities(points, times):
    q, t = np.asarray(points, dtype=float), np.asarray(times, dtype=float)
    slope = np.diff(q, axis=0) / np.diff(t)[:, None]
    v = np.zeros_like(q)
    v[1:-1] = (slope[:-1] + slope[1:]) / 2
    return v
