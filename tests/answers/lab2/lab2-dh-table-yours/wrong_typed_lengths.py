"""Wrong: the paper's lengths typed in, right only for the default arm."""
DH_CONVENTION = "standard"


def my_dh_table():
    rows = [(0, 63, 0, -90), (-90, 0, 145, 0), (90, 0, 170, 0), (90, 0, 0, 90), (0, 110, 0, 0)]
    return [dict(offset=o, d=d, a=a, alpha=al) for o, d, a, al in rows]
