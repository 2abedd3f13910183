"""Wrong: the CRC taken over the body with the '#' left out."""
def frame(seq, verb, *args):
    body = " ".join([f"#{seq}", verb, *(str(a) for a in args)])
    return f"{body}*{crc8(body[1:].encode()):02X}\n"
