"""Wrong: the arm's joint_positions compute the answer."""
def joint_points(q):
    return arm.joint_positions(q)
