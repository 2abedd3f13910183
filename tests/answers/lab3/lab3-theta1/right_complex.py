"""Right: the phase of x + iy."""
import cmath

def theta1(x, y):
    return cmath.phase(complex(x, y)) * 180 / math.pi
