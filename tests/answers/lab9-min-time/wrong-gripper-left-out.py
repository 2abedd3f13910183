# only the four arm joints: a gripper that has farther to turn is forgotten
def min_time(q0, q1, speed=MG995_DPS):
    d = np.abs(np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float))[:4]
    return float(1.5 * d.max() / speed)
