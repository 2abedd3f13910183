"""Wrong: duplicates compared without modulo 360."""
def all_solutions(p):
    found = []
    for reach in ("front", "back"):
        for tool in ("forward", "backward"):
            for elbow in ("up", "down"):
                try:
                    q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)
                except Unreachable:
                    continue
                if not any(np.allclose(q, s, atol=1e-9) for s in found):
                    found.append(q)
    return found
