"""Wrong: numeric words turned into ints."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    body, _, crc = text.rpartition("*")
    if int(crc, 16) != crc8(body.encode()):
        raise ValueError("bad CRC")
    seq, *words = body[1:].split(" ")
    return int(seq), [int(w) if w.lstrip("-").isdigit() else w for w in words]
