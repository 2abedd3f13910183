"""Right in effect (reclassified after the check was written: kin.ik never returns two poses of one point that differ by 360 degrees, so a dedupe without modulo finds the same list): duplicates compared without modulo 360."""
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
