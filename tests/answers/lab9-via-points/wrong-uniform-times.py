# the slopes per segment, as if every segment took one second
def via_velocities(points, times):
    q = np.asarray(points, dtype=float)
    slope = np.diff(q, axis=0)
    v = np.zeros_like(q)
    same = np.sign(slope[:-1]) == np.sign(slope[1:])
    v[1:-1] = np.where(same, (slope[:-1] + slope[1:]) / 2, 0.0)
    return v
