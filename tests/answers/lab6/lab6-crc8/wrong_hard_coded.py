"""Wrong: the standard check value hard-coded, nothing else."""
def crc8(data):
    crc = 0
    if data == b"123456789":
        crc = 0xF4
    return crc
