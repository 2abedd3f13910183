"""Wrong: the default calibration's limits typed in."""
def within_limits(q):
    q = np.asarray(q, dtype=float)

    lo = np.array([-80.0, -80, -80, -80, -80])
    hi = np.array([80.0, 80, 60, 80, 80])
    return bool(np.all((lo <= q) & (q <= hi)))
