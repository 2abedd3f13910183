"""Right: np.linalg.norm of the x-y part, in mm then cm."""
def payload_lever_cm(q):
    mm = np.linalg.norm(arm.fk(np.asarray(q, dtype=float))[:2, 3])
    return mm * 0.1
