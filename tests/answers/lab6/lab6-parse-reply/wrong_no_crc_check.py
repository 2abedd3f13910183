"""Wrong: never compares the CRC, a damaged reply is believed."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    body, _, crc = text.rpartition("*")
    seq, *words = body[1:].split(" ")
    return int(seq), words
