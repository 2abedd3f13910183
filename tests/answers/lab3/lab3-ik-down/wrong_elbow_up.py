"""Wrong: the elbow-up solution again, right only for a straight elbow."""
def ik_down(x, y, z):
    return ik_up(x, y, z)
