"""The PNG writer the scripts share (numpy and the standard library only)."""
import os
import struct
import zlib


def write_png(image, path):
    """An RGB uint8 [H, W, 3] image as PNG, written to a temporary file and renamed."""
    raw = b"".join(b"\x00" + image[y].tobytes() for y in range(image.shape[0]))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", image.shape[1], image.shape[0], 8, 2, 0, 0, 0)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) +
                chunk(b"IEND", b""))
    os.replace(tmp, path)
