"""Wrong: lower-case hex, right only when the CRC has no letter."""
def frame(seq, verb, *args):
    body = " ".join([f"#{seq}", verb, *(str(a) for a in args)])
    return f"{body}*{crc8(body.encode()):02x}\n"
