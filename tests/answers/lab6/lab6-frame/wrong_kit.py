"""Wrong: the protocol's encode_command computes the answer."""
def frame(seq, verb, *args):
    return P.encode_command(seq, verb, *args).decode()
