#!/usr/bin/env python3
"""A PNG decoder of its own (Python's zlib, no libpng, no PIL), for tests/cli/cli_png_frames.sh.

decode(path) checks the signature, walks the chunks (every CRC; IHDR first, 8-bit RGB or
RGBA, not interlaced; IDAT chunks consecutive; IEND last, nothing after it), inflates the
IDAT stream (zlib checks its Adler-32), undoes the five row filters of ISO/IEC 15948 §9
and returns (width, height, RGBA bytes) with alpha 255 for RGB.

usage: png_decode.py check FILE...          decode each file, print one line per file
       png_decode.py same FILE...           every file decodes to the first one's pixels
       png_decode.py restore FILE OUT.png   FILE's pixels as a stored-deflate PNG (filter 0)
"""
import struct
import sys
import zlib


def chunks(b, path):
    if b[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: no PNG signature")
    at = 8
    while at < len(b):
        if len(b) - at < 12:
            raise ValueError(f"{path}: chunk cut at byte {at}")
        (n,) = struct.unpack(">I", b[at:at + 4])
        kind, data = b[at + 4:at + 8], b[at + 8:at + 8 + n]
        if len(data) != n or len(b) < at + 12 + n:
            raise ValueError(f"{path}: chunk {kind!r} runs past the end")
        (crc,) = struct.unpack(">I", b[at + 8 + n:at + 12 + n])
        if zlib.crc32(kind + data) != crc:
            raise ValueError(f"{path}: chunk {kind!r} at byte {at}: bad CRC")
        yield kind, data
        at += 12 + n


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def unfilter(raw, w, h, bpp, path):
    stride = w * bpp
    if len(raw) != h * (stride + 1):
        raise ValueError(f"{path}: {len(raw)} bytes of rows, want {h * (stride + 1)}")
    out = bytearray(h * stride)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        row = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 0:
            pass
        elif f == 1:
            for i in range(bpp, stride):
                row[i] = (row[i] + row[i - bpp]) & 255
        elif f == 2:
            row = bytearray((r + p) & 255 for r, p in zip(row, prev))
        elif f == 3:
            for i in range(stride):
                left = row[i - bpp] if i >= bpp else 0
                row[i] = (row[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                left = row[i - bpp] if i >= bpp else 0
                ul = prev[i - bpp] if i >= bpp else 0
                row[i] = (row[i] + paeth(left, prev[i], ul)) & 255
        else:
            raise ValueError(f"{path}: row {y}: filter type {f}")
        out[y * stride:(y + 1) * stride] = row
        prev = row
    return out


def decode(path):
    b = open(path, "rb").read()
    seen = [(k, d) for k, d in chunks(b, path)]
    kinds = [k for k, _ in seen]
    if not kinds or kinds[0] != b"IHDR" or len(seen[0][1]) != 13:
        raise ValueError(f"{path}: IHDR is not the first chunk")
    if kinds[-1] != b"IEND" or kinds.count(b"IEND") != 1:
        raise ValueError(f"{path}: IEND is not the last chunk (or nothing after it)")
    first = kinds.index(b"IDAT") if b"IDAT" in kinds else -1
    n_idat = kinds.count(b"IDAT")
    if first < 0 or kinds[first:first + n_idat] != [b"IDAT"] * n_idat:
        raise ValueError(f"{path}: IDAT chunks missing or not consecutive")
    w, h, depth, ctype, comp, filt, lace = struct.unpack(">IIBBBBB", seen[0][1])
    if depth != 8 or ctype not in (2, 6) or comp or filt or lace:
        raise ValueError(f"{path}: IHDR depth {depth} type {ctype} {comp}/{filt}/{lace}: not 8-bit RGB(A)")
    raw = zlib.decompress(b"".join(d for k, d in seen if k == b"IDAT"))
    bpp = 3 if ctype == 2 else 4
    px = unfilter(raw, w, h, bpp, path)
    if bpp == 3:
        rgba = bytearray(w * h * 4)
        rgba[0::4], rgba[1::4], rgba[2::4] = px[0::3], px[1::3], px[2::3]
        rgba[3::4] = b"\xff" * (w * h)
        px = rgba
    return w, h, bytes(px), n_idat, ctype


def write_stored(path, w, h, rgba):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    rows = b"".join(b"\x00" + rgba[y * w * 4:(y + 1) * w * 4] for y in range(h))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows, 0)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def main(argv):
    try:
        if argv[1] == "check":
            for p in argv[2:]:
                w, h, _, n_idat, ctype = decode(p)
                print(f"{p}: {w}x{h} colour type {ctype}, {n_idat} IDAT")
        elif argv[1] == "same":
            w0, h0, px0, _, _ = decode(argv[2])
            for p in argv[3:]:
                w, h, px, _, _ = decode(p)
                if (w, h, px) != (w0, h0, px0):
                    print(f"{p}: pixels differ from {argv[2]}")
                    return 1
        elif argv[1] == "restore":
            w, h, px, _, _ = decode(argv[2])
            write_stored(argv[3], w, h, px)
        else:
            print(__doc__)
            return 2
    except (ValueError, zlib.error, OSError) as e:
        print(f"png_decode: {e}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
