"""Right: rot_y and rot_z from the given rot_x by permuting the axes."""
def rot_y(theta):
    P = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0], [0, 0, 0, 1.0]])  # x->z, y->x, z->y
    return P.T @ rot_x(theta) @ P

def rot_z(theta):
    P = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])
    return P.T @ rot_x(theta) @ P
