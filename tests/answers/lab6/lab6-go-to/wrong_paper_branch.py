"""Wrong: the paper's branch from kin.ik, the validator never chooses."""
def go_to(link, p, duration=0.5):
    q = kin.ik(p)
    link.move(q, duration=duration)
    return link.state().pose
