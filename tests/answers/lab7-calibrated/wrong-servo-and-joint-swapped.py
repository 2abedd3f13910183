def calibrated(readings):
    data = calibration.load(None).to_dict()
    for name, pairs in readings.items():
        servo, joint = zip(*pairs)
        zero, d = fit_servo(joint, servo)
        data["joints"][name]["zero_deg"] = zero
        data["joints"][name]["direction"] = int(d)
    data["name"] = "my arm"
    return data
