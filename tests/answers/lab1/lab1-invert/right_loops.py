"""Right: element by element with loops."""
def invert(m):
    m = np.asarray(m, dtype=float)

    out = [[0.0] * 4 for _ in range(4)]
    for i in range(3):
        for j in range(3):
            out[i][j] = m[j, i]
        out[i][3] = -sum(m[j, i] * m[j, 3] for j in range(3))
    out[3][3] = 1.0
    return np.array(out)
