"""Wrong: rot_z uses |theta|, right only for non-negative angles."""
def rot_y(theta):
    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])

def rot_z(theta):
    c, s = np.cos(np.radians(abs(theta))), np.sin(np.radians(abs(theta)))
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
