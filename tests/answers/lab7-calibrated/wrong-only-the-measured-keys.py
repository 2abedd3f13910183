def calibrated(readings):
    out = {"name": "my arm", "joints": {}}
    for name, pairs in readings.items():
        zero, d = fit_servo(*zip(*pairs))
        out["joints"][name] = {"zero_deg": zero, "direction": d}
    return out
