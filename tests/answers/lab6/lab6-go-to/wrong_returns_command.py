"""Wrong: returns the commanded angles, not the pose the arm reports."""
def go_to(link, p, duration=0.5):
    q = arm.ik(p, valid_only=True, near=link.state().pose)
    link.move(q, duration=duration)
    return q
