"""Right: returns the reported pose as a numpy array."""
def go_to(link, p, duration=0.5):
    q = arm.ik(np.asarray(p, dtype=float), valid_only=True, near=np.asarray(link.state().pose))
    link.move(q, duration=float(duration))
    return np.array(link.state().pose, dtype=float)
