"""Wrong: the kit's planar segment_distance in x-z, y ignored."""
def segment_distance(a, b, c, d):
    a, b, c, d = (np.asarray(v, dtype=float) for v in (a, b, c, d))

    from jerimun import collision
    return float(collision.segment_distance(np, a[0], a[2], b[0], b[2], c[0], c[2], d[0], d[2]))
