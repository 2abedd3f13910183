"""Wrong: duration ignored (the link's default)."""
def go_to(link, p, duration=0.5):
    q = arm.ik(p, valid_only=True, near=link.state().pose)
    link.move(q)
    return link.state().pose
