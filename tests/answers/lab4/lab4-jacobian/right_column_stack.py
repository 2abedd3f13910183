"""Right: np.column_stack of the four columns."""
def jacobian(q, h=1e-6):
    q = np.asarray(q, dtype=float)
    J = np.zeros((3, 4))

    E = np.eye(5) * h
    cols = [(kin.fk(q + E[i])[:3, 3] - kin.fk(q - E[i])[:3, 3]) / (2 * h) for i in range(4)]
    return np.column_stack(cols)
