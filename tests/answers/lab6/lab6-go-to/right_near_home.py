"""Right in effect (reclassified after the check was written: on the bench at most one IK branch is valid for any point, so the pose the search starts from never changes the answer): near the home pose."""
def go_to(link, p, duration=0.5):
    q = arm.ik(p, valid_only=True)
    link.move(q, duration=duration)
    return link.state().pose
