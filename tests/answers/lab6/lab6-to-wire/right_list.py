"""Right: the values right, returned as a list (a sequence is accepted)."""
def to_wire(q):
    import math
    return [int(math.copysign(math.floor(abs(x) * 10 + 0.5), x)) for x in q]
