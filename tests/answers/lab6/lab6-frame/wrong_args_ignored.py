"""Wrong: the arguments left out, right only for verbs without arguments."""
def frame(seq, verb, *args):
    body = f"#{seq} {verb}"
    return f"{body}*{crc8(body.encode()):02X}\n"
