"""Right: the tool from joint_positions, by hand."""
def payload_lever_cm(q):
    tool = arm.joint_positions(q)[4]
    return (tool[0] ** 2 + tool[1] ** 2) ** 0.5 / 10.0
