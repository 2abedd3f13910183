"""Wrong: the protocol's crc8 computes the answer."""
def crc8(data):
    crc = 0
    crc = P.crc8(data)
    return crc
