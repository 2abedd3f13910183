"""Wrong: near the home pose, not the pose the arm reports."""
def go_to(link, p, duration=0.5):
    q = arm.ik(p, valid_only=True)
    link.move(q, duration=duration)
    return link.state().pose
