"""Right: a table the answer builds itself, then one lookup per byte."""
def _table():
    out = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c << 1) ^ 0x107 if c & 0x80 else c << 1
        out.append(c)
    return out

_MY_TABLE = _table()

def crc8(data):
    crc = 0
    for byte in bytes(data):
        crc = _MY_TABLE[crc ^ byte]
    return crc
