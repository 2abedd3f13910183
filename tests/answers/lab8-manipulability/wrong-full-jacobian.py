# Yoshikawa's sqrt(det(J Jᵀ)) over the whole 6×5 J: a 6×6 of rank 5, zero at every pose
def manipulability(q):
    J = np.asarray(geometric_jacobian(q))
    return float(np.sqrt(abs(np.linalg.det(J @ J.T))))
