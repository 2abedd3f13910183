"""Right: %-formatting."""
def frame(seq, verb, *args):
    body = "#%d %s" % (seq, verb) + "".join(" %s" % a for a in args)
    return "%s*%02X\n" % (body, crc8(body.encode("ascii")))
