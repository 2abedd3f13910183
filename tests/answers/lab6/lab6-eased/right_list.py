"""Right: element by element, a list."""
def eased(q0, q1, u):
    s = 3 * u * u - 2 * u * u * u
    return [a + (b - a) * s for a, b in zip(q0, q1)]
