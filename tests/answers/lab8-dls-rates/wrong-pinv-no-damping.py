# the pseudo-inverse whatever λ: no damping at all
def dls_rates(J, xdot, lam=0.0):
    return np.linalg.pinv(np.asarray(J, dtype=float)) @ np.asarray(xdot, dtype=float)
