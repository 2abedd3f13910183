"""Right: string concatenation and format(crc, '02X')."""
def frame(seq, verb, *args):
    body = "#" + str(seq) + " " + verb
    for a in args:
        body += " " + str(a)
    return body + "*" + format(crc8(bytes(body, "ascii")), "02X") + "\n"
