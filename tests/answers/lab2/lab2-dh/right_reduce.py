"""Right: functools.reduce over a list of links, a combined translation."""
import functools

def dh_link(theta, d, a, alpha):
    return kin.rot_z(theta) @ kin.trans(a, 0, d) @ kin.rot_x(alpha)

def fk_from_dh(q, table):
    mats = [dh_link(t + r["offset"], r["d"], r["a"], r["alpha"]) for t, r in zip(q, table)]
    return functools.reduce(lambda A, B: A @ B, mats, np.eye(4))
