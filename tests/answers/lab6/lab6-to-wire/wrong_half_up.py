"""Wrong: half up (floor(x + 0.5)), right only for positive angles."""
def to_wire(q):
    import math
    return tuple(int(math.floor(x * 10 + 0.5)) for x in q)
