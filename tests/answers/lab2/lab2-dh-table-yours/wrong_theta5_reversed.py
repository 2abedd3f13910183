"""Wrong (added after reading the old checks): the tool point is right, but theta5 turns the tool frame the wrong way."""
DH_CONVENTION = "standard"


def my_dh_table():
    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4
    rows = [(0, a1, 0, -90), (-90, 0, a2, 0), (90, 0, a3, 0), (90, 0, 0, -90), (0, -a4, 0, 0)]
    return [dict(offset=o, d=d, a=a, alpha=al) for o, d, a, al in rows]
