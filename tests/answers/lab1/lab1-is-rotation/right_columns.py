"""Right: unit columns, perpendicular pairs and x cross y = z (a right hand)."""
def is_rotation(m, tol=1e-9):
    m = np.asarray(m, dtype=float)

    x, y, z = m[:, 0], m[:, 1], m[:, 2]
    unit = all(abs(v @ v - 1) <= tol for v in (x, y, z))
    perp = all(abs(u @ v) <= tol for u, v in ((x, y), (y, z), (x, z)))
    return bool(unit and perp and abs(np.linalg.det(m) - 1) <= tol)
