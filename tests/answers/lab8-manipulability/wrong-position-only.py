# the position Jacobian alone (3×4): not zero at a straight elbow, where the wrist can make up
def manipulability(q):
    Jv = np.asarray(geometric_jacobian(q))[:3, :4]
    return float(np.sqrt(np.linalg.det(Jv @ Jv.T)))
