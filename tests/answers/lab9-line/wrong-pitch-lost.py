# the branch kept, but a4 brought back level: the pitch q0 had is lost
def line_poses(q0, p1, n):
    p0 = kin.fk(q0)[:3, 3]
    name = next(k for k, s in kin.ik_branches(p0, pitch=kin.tool_pitch(q0)).items()
                if np.allclose(kin.wrap180(s[:4] - np.asarray(q0[:4])), 0, atol=1e-6))
    reach, elbow, tool = name.split("/")
    points = p0 + (np.asarray(p1, dtype=float) - p0) * np.linspace(0, 1, n + 1)[:, None]
    return np.array([kin.ik(p, reach=reach, elbow=elbow, tool=tool, theta5=q0[4]) for p in points])
