"""Wrong: int() truncates, right only on exact tenths."""
def to_wire(q):
    return tuple(int(x * 10) for x in q)
