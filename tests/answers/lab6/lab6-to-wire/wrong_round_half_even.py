"""Wrong: Python's round, half to even."""
def to_wire(q):
    return tuple(int(round(x * 10)) for x in q)
