# kin.ik's default branch (front, elbow up, tool forward) whatever q0 was on
def line_poses(q0, p1, n):
    p0 = kin.fk(q0)[:3, 3]
    points = p0 + (np.asarray(p1, dtype=float) - p0) * np.linspace(0, 1, n + 1)[:, None]
    return np.array([kin.ik(p, pitch=kin.tool_pitch(q0), theta5=q0[4]) for p in points])
