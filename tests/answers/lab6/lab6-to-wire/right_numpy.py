"""Right: numpy sign and floor, converted to Python ints."""
def to_wire(q):
    a = np.asarray(q, dtype=float) * 10
    return tuple(int(v) for v in np.sign(a) * np.floor(np.abs(a) + 0.5))
