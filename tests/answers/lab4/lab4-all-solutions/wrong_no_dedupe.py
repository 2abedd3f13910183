"""Wrong: duplicates kept (a straight elbow gives up = down)."""
def all_solutions(p):
    found = []
    for reach in ("front", "back"):
        for tool in ("forward", "backward"):
            for elbow in ("up", "down"):
                try:
                    found.append(kin.ik(p, reach=reach, elbow=elbow, tool=tool))
                except Unreachable:
                    continue
    return found
