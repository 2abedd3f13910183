"""Wrong: Rz Ry T, right only when theta2 = 0 (Rz and a lift along z commute)."""
def shoulder_frame(theta1, theta2):
    return rot_z(theta1) @ rot_y(theta2) @ trans(0, 0, 63)
