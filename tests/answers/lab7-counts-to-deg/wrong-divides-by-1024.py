def counts_to_deg(counts, lo, hi):
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return lo + (hi - lo) * np.asarray(counts) / 1024
