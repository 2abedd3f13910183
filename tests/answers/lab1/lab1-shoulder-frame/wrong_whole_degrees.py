"""Wrong: rounds both angles to whole degrees."""
def shoulder_frame(theta1, theta2):
    return trans(0, 0, 63) @ rot_z(round(theta1)) @ rot_y(round(theta2))
