"""Wrong: rot_y fills and returns one module-level array on every call."""
_RY = np.eye(4)

def rot_y(theta):
    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))
    _RY[0, 0], _RY[0, 2], _RY[2, 0], _RY[2, 2] = c, s, -s, c
    return _RY

def rot_z(theta):
    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
