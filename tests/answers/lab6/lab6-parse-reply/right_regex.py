"""Right: a regular expression."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    import re
    m = re.fullmatch(r"\$(\d+)((?: [^ *]+)*)\*([0-9A-Fa-f]{2})", text)
    if m is None or int(m.group(3), 16) != crc8(text[:text.rindex("*")].encode()):
        raise ValueError(f"bad reply {text!r}")
    return int(m.group(1)), m.group(2).split()
