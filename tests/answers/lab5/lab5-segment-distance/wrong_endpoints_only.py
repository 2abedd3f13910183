"""Wrong: only the four end-to-segment distances, wrong for two bars crossing."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    def to_segment(p, e, f):
        ef = f - e
        t = 0.0 if ef @ ef == 0 else np.clip((p - e) @ ef / (ef @ ef), 0.0, 1.0)
        return float(np.linalg.norm(p - e - t * ef))

    return min(to_segment(a, c, d), to_segment(b, c, d), to_segment(c, a, b), to_segment(d, a, b))
