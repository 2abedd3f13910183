"""Wrong: compares only the CRC's last hex digit."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    body, _, crc = text.rpartition("*")
    if int(crc[-1], 16) != crc8(body.encode()) % 16:
        raise ValueError("bad CRC")
    seq, *words = body[1:].split(" ")
    return int(seq), words
