#!/usr/bin/env python3
"""Writes small environment-map seeds for the env_map fuzz target into the folder given
(default: beside this script): Radiance .hdr files (flat scanlines, and the new-style RLE)
and uncompressed scanline OpenEXR files (float and half channels), written from the format
specifications, so the corpus does not start from Kinema's own encoder output only."""
import math, os, struct, sys

out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
os.makedirs(out, exist_ok=True)

def sky(w, h):
    for y in range(h):
        for x in range(w):
            t = (y + 0.5) / h
            sun = 50.0 if (x, y) == (w * 2 // 3, h // 4) else 0.0
            yield (0.2 + t + sun, 0.3 + 0.5 * t + sun, 0.9 - 0.4 * t + sun)

def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes(4)
    mant, e = math.frexp(m)
    s = mant * 256.0 / m
    return bytes([int(r * s), int(g * s), int(b * s), e + 128])

def hdr_flat(w, h):
    data = b"".join(rgbe(*p) for p in sky(w, h))
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + data

def hdr_rle(w, h):
    px = list(sky(w, h))
    body = bytearray()
    for y in range(h):
        row = [rgbe(*px[y * w + x]) for x in range(w)]
        body += bytes([2, 2, w >> 8, w & 255])
        for c in range(4):
            vals = [p[c] for p in row]
            i = 0
            while i < w:  # literal runs of up to 128
                n = min(128, w - i)
                body += bytes([n]) + bytes(vals[i:i + n])
                i += n
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + bytes(body)

def attr(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value

def exr(w, h, half):
    ptype, size = (1, 2) if half else (2, 4)
    chans = b"".join(c.encode() + b"\0" + struct.pack("<iBBBBii", ptype, 0, 0, 0, 0, 1, 1) for c in "BGR") + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = (b"\x76\x2f\x31\x01" + struct.pack("<I", 2)
              + attr("channels", "chlist", chans) + attr("compression", "compression", b"\0")
              + attr("dataWindow", "box2i", box) + attr("displayWindow", "box2i", box)
              + attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
              + attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
              + attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    px = list(sky(w, h))
    fmt = "<e" if half else "<f"
    blocks = []
    for y in range(h):
        row = px[y * w:(y + 1) * w]
        data = b"".join(struct.pack(fmt, p[c]) for c in (2, 1, 0) for p in row)
        blocks.append(struct.pack("<ii", y, len(data)) + data)
    offset = len(header) + 8 * h
    table = b""
    for b in blocks:
        table += struct.pack("<Q", offset)
        offset += len(b)
    return header + table + b"".join(blocks)

files = {
    "sky_flat_16x8.hdr": hdr_flat(16, 8),
    "sky_rle_32x16.hdr": hdr_rle(32, 16),
    "sky_float_16x8.exr": exr(16, 8, False),
    "sky_half_8x4.exr": exr(8, 4, True),
}
for name, data in files.items():
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)
print(f"wrote {len(files)} environment seeds to {out}")
