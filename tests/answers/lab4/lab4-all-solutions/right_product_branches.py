"""Right: over kin.BRANCHES names, dedupe with wrap180."""
def all_solutions(p):
    found = []
    for name in kin.BRANCHES:
        reach, elbow, tool = name.split("/")
        try:
            q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)
        except Unreachable:
            continue
        if all(np.max(np.abs(kin.wrap180(q - s))) > 1e-7 for s in found):
            found.append(q)
    return found
