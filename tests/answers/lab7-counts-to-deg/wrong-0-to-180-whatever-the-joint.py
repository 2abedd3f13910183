def counts_to_deg(counts, lo, hi):
    return np.asarray(counts) * 180 / 1023 - 90
