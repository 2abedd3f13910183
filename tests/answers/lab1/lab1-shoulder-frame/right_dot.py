"""Right: the same product with np.dot, grouped the other way."""
def shoulder_frame(theta1, theta2):
    return np.dot(trans(0, 0, 63), np.dot(rot_z(theta1), rot_y(theta2)))
