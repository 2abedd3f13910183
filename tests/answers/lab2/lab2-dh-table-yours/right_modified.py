"""Right: a modified (Craig) table."""
DH_CONVENTION = "modified"


def my_dh_table():
    a1, a2, a3, a4 = arm.a1, arm.a2, arm.a3, arm.a4
    return [
        {"offset": 0.0, "d": a1, "a": 0.0, "alpha": 0.0},
        {"offset": -90.0, "d": 0.0, "a": 0.0, "alpha": -90.0},
        {"offset": 90.0, "d": 0.0, "a": a2, "alpha": 0.0},
        {"offset": 90.0, "d": 0.0, "a": a3, "alpha": 0.0},
        {"offset": 0.0, "d": a4, "a": 0.0, "alpha": 90.0},
    ]
