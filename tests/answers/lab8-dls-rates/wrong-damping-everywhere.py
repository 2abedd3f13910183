# λ² added to every entry of J Jᵀ (broadcast), not to its diagonal
def dls_rates(J, xdot, lam=0.0):
    J, xdot = np.asarray(J, dtype=float), np.asarray(xdot, dtype=float)
    return J.T @ np.linalg.solve(J @ J.T + lam**2, xdot)
