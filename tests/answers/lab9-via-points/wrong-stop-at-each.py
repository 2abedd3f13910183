# zero velocity at every via point: the arm stops at each one
def via_velocities(points, times):
    return np.zeros_like(np.asarray(points, dtype=float))
