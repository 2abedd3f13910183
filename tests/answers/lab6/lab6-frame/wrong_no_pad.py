"""Wrong: no zero pad, wrong for a CRC below 0x10."""
def frame(seq, verb, *args):
    body = " ".join([f"#{seq}", verb, *(str(a) for a in args)])
    return f"{body}*{crc8(body.encode()):X}\n"
