def master_frames(readings, lo, hi, deadband=8):
    readings = np.asarray(readings)
    frames, last = [], readings[0]
    for i, raw in enumerate(readings[1:], start=1):
        if np.any(np.abs(raw - last) >= deadband):
            frames.append((i, counts_to_deg(raw, lo, hi)))
            last = raw
    return frames
