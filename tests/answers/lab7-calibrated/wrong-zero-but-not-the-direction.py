def calibrated(readings):
    data = calibration.load(None).to_dict()
    for name, pairs in readings.items():
        zero, _ = fit_servo(*zip(*pairs))
        data["joints"][name]["zero_deg"] = zero
    data["name"] = "my arm"
    return data
