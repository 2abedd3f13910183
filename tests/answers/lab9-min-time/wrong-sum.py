# the joints' travels added up, as if they moved one after another
def min_time(q0, q1, speed=MG995_DPS):
    return float(1.5 * np.sum(np.abs(np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float))) / speed)
