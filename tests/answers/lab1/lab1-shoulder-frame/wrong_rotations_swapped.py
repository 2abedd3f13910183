"""Wrong: T Ry Rz, right only when theta1 or theta2 is 0."""
def shoulder_frame(theta1, theta2):
    return trans(0, 0, 63) @ rot_y(theta2) @ rot_z(theta1)
