"""Right: the standard table built with floats in a loop."""
DH_CONVENTION = "standard"


def my_dh_table():
    offsets = [0.0, -90.0, 90.0, 90.0, 0.0]
    ds = [float(arm.a1), 0.0, 0.0, 0.0, float(arm.a4)]
    As = [0.0, float(arm.a2), float(arm.a3), 0.0, 0.0]
    alphas = [-90.0, 0.0, 0.0, 90.0, 0.0]
    table = []
    for i in range(5):
        table.append({"alpha": alphas[i], "a": As[i], "d": ds[i], "offset": offsets[i]})
    return table
