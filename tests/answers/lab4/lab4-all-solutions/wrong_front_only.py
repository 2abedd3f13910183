"""Wrong: only the front branches."""
def all_solutions(p):
    found = []
    for tool in ("forward", "backward"):
        for elbow in ("up", "down"):
            try:
                q = kin.ik(p, reach="front", elbow=elbow, tool=tool)
            except Unreachable:
                continue
            if not any(np.allclose((q - s + 180) % 360 - 180, 0, atol=1e-9) for s in found):
                found.append(q)
    return found
