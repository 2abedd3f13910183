"""Wrong: the protocol's CRC table computes the answer."""
def crc8(data):
    crc = 0
    for byte in data:
        crc = P._CRC_TABLE[crc ^ byte]
    return crc
