# the determinant itself: negative on half the poses
def manipulability(q):
    J = np.asarray(geometric_jacobian(q))
    return float(np.linalg.det(np.vstack([J[:3, :4], [0.0, 1.0, 1.0, 1.0]])))
