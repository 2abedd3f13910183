"""Wrong: crc reset for every byte, right only for one-byte data."""
def crc8(data):
    crc = 0
    for byte in data:
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc
