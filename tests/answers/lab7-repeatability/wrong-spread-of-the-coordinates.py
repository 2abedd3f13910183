def repeatability(points):
    p = np.asarray(points, dtype=float)
    return float(np.linalg.norm(3 * p.std(axis=0, ddof=1)))
