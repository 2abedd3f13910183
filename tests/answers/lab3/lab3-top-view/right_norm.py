"""Right: np.linalg.norm."""
def top_view(x, y):
    return float(np.linalg.norm([x, y])) - arm.a4
