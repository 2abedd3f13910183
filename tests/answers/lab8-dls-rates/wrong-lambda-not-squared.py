# λ instead of λ² on the diagonal
def dls_rates(J, xdot, lam=0.0):
    J, xdot = np.asarray(J, dtype=float), np.asarray(xdot, dtype=float)
    return J.T @ np.linalg.solve(J @ J.T + lam * np.eye(J.shape[0]), xdot)
