# the average speed at the limit: the cubic's peak, 1.5 times the average, goes past it
def min_time(q0, q1, speed=MG995_DPS):
    return float(np.max(np.abs(np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float))) / speed)
