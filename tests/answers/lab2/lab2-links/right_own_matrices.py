"""Right: rotations and translations written by hand, not the kit's."""
def _ry(t):
    c, s = np.cos(np.radians(t)), np.sin(np.radians(t))
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])

def _rz(t):
    c, s = np.cos(np.radians(t)), np.sin(np.radians(t))
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

def _up(d):
    m = np.eye(4)
    m[2, 3] = d
    return m

def links(q):
    t1, t2, t3, t4, t5 = (float(v) for v in q)
    return (_up(arm.a1) @ _rz(t1) @ _ry(t2), _up(arm.a2) @ _ry(90 + t3),
            _up(arm.a3) @ _ry(t4), _up(arm.a4) @ _rz(t5))
