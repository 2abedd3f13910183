"""Wrong: the tool lands right but its frame is turned 90 degrees about its own axis."""
DH_CONVENTION = "standard"


def my_dh_table():
    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4
    rows = [(0, a1, 0, -90), (-90, 0, a2, 0), (90, 0, a3, 0), (90, 0, 0, 90), (90, a4, 0, 0)]
    return [dict(offset=o, d=d, a=a, alpha=al) for o, d, a, al in rows]
