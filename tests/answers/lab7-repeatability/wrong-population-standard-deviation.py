def repeatability(points):
    p = np.asarray(points, dtype=float)
    l = np.linalg.norm(p - p.mean(axis=0), axis=1)
    return float(l.mean() + 3 * l.std())
