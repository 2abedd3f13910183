"""Wrong: the protocol's parse_line computes the answer."""
def parse_reply(line):
    text = line.decode("ascii").rstrip("\r\n")

    f = P.parse_line(line)
    return f.seq, [str(w) for w in f.words] if hasattr(f, "words") else list(f.args)
