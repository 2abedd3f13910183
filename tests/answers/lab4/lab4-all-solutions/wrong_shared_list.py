"""Wrong: one module-level list, cleared and returned on every call."""
_FOUND = []

def all_solutions(p):
    _FOUND.clear()
    for reach in ("front", "back"):
        for tool in ("forward", "backward"):
            for elbow in ("up", "down"):
                try:
                    q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)
                except Unreachable:
                    continue
                if not any(np.allclose((q - s + 180) % 360 - 180, 0, atol=1e-9) for s in _FOUND):
                    _FOUND.append(q)
    return _FOUND
