"""Right: the standard DH matrix written out in closed form."""
def dh_link(theta, d, a, alpha):
    ct, st = np.cos(np.radians(theta)), np.sin(np.radians(theta))
    ca, sa = np.cos(np.radians(alpha)), np.sin(np.radians(alpha))
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])

def fk_from_dh(q, table):
    M = np.identity(4)
    for i, row in enumerate(table):
        M = M @ dh_link(q[i] + row["offset"], row["d"], row["a"], row["alpha"])
    return M
