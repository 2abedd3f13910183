"""Wrong: 7 shifts per byte."""
def crc8(data):
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(7):
            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc
