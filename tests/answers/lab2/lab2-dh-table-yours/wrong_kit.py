"""Wrong: returns the kit's own DH table."""
DH_CONVENTION = "standard"


def my_dh_table():
    return kin.dh_table(arm.lengths)
