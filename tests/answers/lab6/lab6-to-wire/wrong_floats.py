"""Wrong: floats, not ints."""
def to_wire(q):
    import math
    return tuple(math.floor(abs(x) * 10 + 0.5) * (1.0 if x >= 0 else -1.0) for x in q)
