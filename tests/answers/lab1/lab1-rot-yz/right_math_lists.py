"""Right: math.cos/math.sin on nested lists, turned into an array."""
import math

def rot_y(theta):
    t = math.radians(theta)
    return np.array([[math.cos(t), 0.0, math.sin(t), 0.0], [0.0, 1.0, 0.0, 0.0],
                     [-math.sin(t), 0.0, math.cos(t), 0.0], [0.0, 0.0, 0.0, 1.0]])

def rot_z(theta):
    t = math.radians(theta)
    m = np.identity(4)
    m[0, 0] = m[1, 1] = math.cos(t)
    m[0, 1], m[1, 0] = -math.sin(t), math.sin(t)
    return m
