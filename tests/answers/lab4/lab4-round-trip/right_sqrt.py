"""Right: sqrt of the sum of squares, keyword call."""
def round_trip_mm(q, elbow="up", ik=kin.ik):
    M = kin.fk(q)
    x, y, z = M[0, 3], M[1, 3], M[2, 3]
    N = kin.fk(ik(np.array([x, y, z]), elbow=elbow))
    return np.sqrt((N[0, 3] - x) ** 2 + (N[1, 3] - y) ** 2 + (N[2, 3] - z) ** 2)
