"""Right: np.block of the identity and the shift column."""
def trans(dx, dy, dz):
    return np.block([[np.eye(3), np.array([[dx], [dy], [dz]], dtype=float)],
                     [np.zeros((1, 3)), np.ones((1, 1))]])
