def master_frames(readings, lo, hi, deadband=8):
    readings = np.asarray(readings)
    frames = []
    for i in range(1, len(readings)):
        if np.any(np.abs(readings[i] - readings[i - 1]) > deadband):
            frames.append((i, counts_to_deg(readings[i], lo, hi)))
    return frames
