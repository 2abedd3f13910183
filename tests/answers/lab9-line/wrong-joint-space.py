# a straight line in joint space: the ends are right, the tool between them bows away
def line_poses(q0, p1, n):
    q1 = arm.ik(p1, valid_only=True, near=q0, pitch=kin.tool_pitch(q0))
    return np.asarray(q0, dtype=float) + (q1 - np.asarray(q0, dtype=float)) * np.linspace(0, 1, n + 1)[:, None]
