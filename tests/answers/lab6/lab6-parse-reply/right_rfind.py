"""Right: str.rfind and a tuple of the words' list."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    star = text.rfind("*")
    if star < 0:
        raise ValueError("no CRC")
    body, crc = text[:star], text[star + 1:]
    if crc8(body.encode()) != int(crc, 16):
        raise ValueError("the CRC does not match: damaged reply")
    parts = body.split()
    return int(parts[0].lstrip("$")), list(parts[1:])
