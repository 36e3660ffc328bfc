"""Writes tests/data/images/: small image files in the variants OpenCV's imwrite cannot make
(palette and low bit-depth PNG, transparency chunks, grey + alpha, Adam7 interlacing, BMP of
1, 4, 8 and 32 bit, top-down BMP, PGM/PPM with unusual maxvals and comments), and the variants
readImage8 refuses (16-bit and RLE BMP, plain-text PGM). tests/runtime/test_image_decoders.cpp reads each
one with readImage8 and with cv::imread and compares the pixels, or checks the refusal.
PIL writes what it can; the rest is assembled here byte by byte.
Run: /usr/bin/python3 weights/tools/make_image_fixtures.py"""
import os
import struct
import zlib

import numpy as np
from PIL import Image

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "data", "images")
H, W = 13, 17  # odd sizes, large enough for every Adam7 pass
rng = np.random.default_rng(12)
rgb = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
grey = rng.integers(0, 256, (H, W), dtype=np.uint8)
alpha = rng.integers(0, 256, (H, W), dtype=np.uint8)


def path(name):
    return os.path.join(OUT, name)


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def write_png(name, depth, colour_type, scanlines, interlace=0, extra=b""):
    """scanlines: the filtered (filter type 0) rows, pass after pass when interlaced."""
    header = struct.pack(">IIBBBBB", W, H, depth, colour_type, 0, 0, interlace)
    with open(path(name), "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", header) + extra +
                png_chunk(b"IDAT", zlib.compress(scanlines)) + png_chunk(b"IEND", b""))


def packed_rows(values, depth):
    rows = b""
    for row in values:
        bits = "".join(format(int(v), "0%db" % depth) for v in row)
        bits += "0" * (-len(bits) % 8)
        rows += b"\0" + bytes(int(bits[i:i + 8], 2) for i in range(0, len(bits), 8))
    return rows


def adam7_scanlines(pixels):
    """pixels: H x W x C array of big-endian sample bytes."""
    rows = b""
    for x0, y0, dx, dy in [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]:
        for row in pixels[y0::dy, x0::dx]:
            rows += b"\0" + row.tobytes()
    return rows


def write_bmp(name, bits, rows_bottom_up, compression=0, height=H, palette=b"", masks=b""):
    data = b"".join(r + b"\0" * (-len(r) % 4) for r in rows_bottom_up) if compression == 0 else rows_bottom_up
    info = struct.pack("<IiiHHIIiiII", 40, W, height, 1, bits, compression, len(data), 2835, 2835,
                       len(palette) // 4, 0) + masks
    offset = 14 + len(info) + len(palette)
    with open(path(name), "wb") as f:
        f.write(b"BM" + struct.pack("<IHHI", offset + len(data), 0, 0, offset) + info + palette + data)


def bgr_rows(pixels):
    return [pixels[y, :, ::-1].tobytes() for y in range(pixels.shape[0])]


def main():
    os.makedirs(OUT, exist_ok=True)
    # PNG
    Image.fromarray(grey).convert("1").save(path("grey1.png"))
    for depth in (2, 4):
        write_png("grey%d.png" % depth, depth, 0, packed_rows(rng.integers(0, 1 << depth, (H, W)), depth))
    Image.fromarray(grey).save(path("grey8_trns.png"), transparency=int(grey[0, 0]))
    Image.fromarray(np.dstack([grey, alpha]), "LA").save(path("grey_alpha8.png"))
    write_png("grey_alpha16.png", 16, 4,
              b"".join(b"\0" + r.tobytes() for r in rng.integers(0, 65536, (H, W, 2)).astype(">u2")))
    Image.fromarray(rgb).quantize(4).save(path("palette2.png"), bits=2)
    Image.fromarray(rgb).quantize(16).save(path("palette4.png"), bits=4)
    Image.fromarray(rgb).quantize(200).save(path("palette8.png"))
    Image.fromarray(rgb).quantize(200).save(path("palette8_trns.png"), transparency=5)
    Image.fromarray(rgb).save(path("rgb8_trns.png"), transparency=tuple(int(v) for v in rgb[0, 0]))
    write_png("rgb8_adam7.png", 8, 2, adam7_scanlines(rgb), interlace=1)
    write_png("rgba16_adam7.png", 16, 6, adam7_scanlines(rng.integers(0, 65536, (H, W, 4)).astype(">u2")), interlace=1)
    write_png("rgb8_gamma.png", 8, 2, b"".join(b"\0" + r.tobytes() for r in rgb),
              extra=png_chunk(b"gAMA", struct.pack(">I", 100000)))  # decoders leave gamma alone
    # BMP
    Image.fromarray(grey).convert("1").save(path("bits1.bmp"))
    nibbles = np.random.default_rng(4).integers(0, 16, (H, W + 1))  # PIL writes no 4-bit BMP
    write_bmp("bits4.bmp", 4, [bytes(int(a) << 4 | int(b) for a, b in zip(r[0::2], r[1::2])) for r in nibbles[::-1]],
              palette=b"".join(bytes([i * 16, 255 - i * 16, i * 7, 0]) for i in range(16)))
    Image.fromarray(rgb).quantize(200).save(path("bits8_palette.bmp"))
    write_bmp("bits32.bmp", 32, [np.concatenate([rgb[y, :, ::-1], alpha[y][:, None]], axis=1).tobytes() for y in reversed(range(H))])
    write_bmp("top_down.bmp", 24, bgr_rows(rgb), height=-H)
    # PGM / PPM: samples are taken as stored, whatever maxval says
    with open(path("max100_comments.pgm"), "wb") as f:
        f.write(b"P5\n# a comment\n17 # another\n13\n100\n" + grey.tobytes())
    with open(path("max1000.pgm"), "wb") as f:
        f.write(b"P5 17 13 1000\n" + rng.integers(0, 1001, (H, W)).astype(">u2").tobytes())
    with open(path("max4095.ppm"), "wb") as f:
        f.write(b"P6\n17 13\n4095\n" + rng.integers(0, 4096, (H, W, 3)).astype(">u2").tobytes())
    # refused
    write_bmp("refused_bits16.bmp", 16, [struct.pack("<%dH" % W, *r) for r in rng.integers(0, 32768, (H, W))])
    rle = b"".join(bytes([W, int(grey[y, 0])]) + b"\0\0" for y in range(H)) + b"\0\1"  # one run per row
    write_bmp("refused_rle8.bmp", 8, rle, compression=1,
              palette=b"".join(bytes([i, i, i, 0]) for i in range(256)))
    with open(path("refused_plain.pgm"), "wb") as f:
        f.write(b"P2\n2 1\n255\n0 255\n")


if __name__ == "__main__":
    main()
