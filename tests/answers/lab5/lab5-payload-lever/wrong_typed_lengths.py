"""Wrong: the default arm's FK, not this arm's."""
from jerimun import kinematics as _kin

def payload_lever_cm(q):
    x, y, z = _kin.fk(q)[:3, 3]
    return float(np.hypot(x, y)) / 10
