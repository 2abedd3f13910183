"""Wrong: theta1 and theta2 swapped, right only when they are equal or 0 and symmetric cases."""
def shoulder_frame(theta1, theta2):
    return trans(0, 0, 63) @ rot_z(theta2) @ rot_y(theta1)
