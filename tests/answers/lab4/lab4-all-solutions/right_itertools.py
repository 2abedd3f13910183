"""Right: itertools.product, another branch order, tolerance 1e-6."""
import itertools

def all_solutions(p):
    found = []
    for elbow, reach, tool in itertools.product(("down", "up"), ("back", "front"),
                                                ("backward", "forward")):
        try:
            q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)
        except Unreachable:
            pass
        else:
            if not any(np.all(np.abs((q - s + 180) % 360 - 180) < 1e-6) for s in found):
                found.append(q)
    return found
