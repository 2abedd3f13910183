"""Right: positional duration, the state read once before."""
def go_to(link, p, duration=0.5):
    here = link.state()
    target = arm.ik(tuple(p), near=here.pose, valid_only=True)
    link.move(list(target), duration)
    return link.state().pose
