#!/usr/bin/env python3
"""Seeds of the fuzz targets image, tum, sun, spec (and manifest's image-frame
keys), written into tests/fuzz/corpus/<target>/: tiny PNG (8/16-bit, grey and
RGB, written here with zlib), binary PGM/PPM 8/16-bit, their truncated and
damaged variants, and text seeds. The JPEG and .mat seeds come from seeds.cpp.

    python3 tests/fuzz/seedgen/images.py
"""
import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "..", "corpus")


def out(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def png(w, h, depth, colour_type, samples):
    """samples: rows of per-pixel tuples; depth 8 or 16; colour_type 0 grey, 2 RGB, 4 grey+alpha, 6 RGBA."""
    raw = b""
    for y, row in enumerate(samples):
        raw += bytes([y % 5])  # every filter type (0 none, 1 sub, 2 up, 3 average, 4 Paeth): bytes as given
        for px in row:
            for v in px:
                raw += struct.pack(">H", v) if depth == 16 else bytes([v])

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def grid(w, h, ch, f):
    return [[tuple(f(x, y, c) for c in range(ch)) for x in range(w)] for y in range(h)]


def pnm(magic, w, h, maxval, values, header=None):
    head = header if header is not None else "%s\n%d %d\n%d\n" % (magic, w, h, maxval)
    body = b"".join(struct.pack(">H", v) if maxval > 255 else bytes([v]) for v in values)
    return head.encode() + body


# ---- image
p16 = png(6, 5, 16, 0, grid(6, 5, 1, lambda x, y, c: 1000 + 997 * x + 4001 * y))
p8g = png(6, 5, 8, 0, grid(6, 5, 1, lambda x, y, c: 40 * x + y))
p8rgb = png(5, 4, 8, 2, grid(5, 4, 3, lambda x, y, c: (60 * x + 30 * y + 80 * c) % 256))
p8rgba = png(4, 3, 8, 6, grid(4, 3, 4, lambda x, y, c: (50 * x + 20 * y + 70 * c) % 256))
p16rgb = png(3, 3, 16, 2, grid(3, 3, 3, lambda x, y, c: (7919 * x + 104729 * y + 31 * c) % 65536))
out("image", "seed-grey16.png", p16)
out("image", "seed-grey8.png", p8g)
out("image", "seed-rgb8.png", p8rgb)
out("image", "seed-rgba8.png", p8rgba)
out("image", "seed-rgb16.png", p16rgb)
out("image", "seed-truncated.png", p16[: len(p16) // 2])
bad_crc = bytearray(p8rgb)
bad_crc[-20] ^= 0x55  # a byte of the compressed IDAT
out("image", "seed-damaged-idat.png", bytes(bad_crc))
huge = bytearray(p8g)
huge[16:24] = struct.pack(">II", 100000, 100000)  # IHDR promises 10^10 pixels
out("image", "seed-huge-header.png", bytes(huge))

g8 = [(13 * i) % 256 for i in range(6 * 4)]
g16 = [(2311 * i + 500) % 65536 for i in range(6 * 4)]
c8 = [(29 * i) % 256 for i in range(4 * 3 * 3)]
c16 = [(4099 * i) % 65536 for i in range(4 * 3 * 3)]
out("image", "seed-grey8.pgm", pnm("P5", 6, 4, 255, g8))
out("image", "seed-grey16.pgm", pnm("P5", 6, 4, 65535, g16))
out("image", "seed-rgb8.ppm", pnm("P6", 4, 3, 255, c8))
out("image", "seed-rgb16.ppm", pnm("P6", 4, 3, 65535, c16))
out("image", "seed-comments-maxval1000.pgm",
    pnm("P5", 3, 2, 1000, [0, 1, 999, 1000, 500, 2], header="P5 # a comment\n3\t# width\n2\r\n1000 "))
out("image", "seed-truncated.ppm", pnm("P6", 4, 3, 65535, c16)[:-5])
out("image", "seed-zero-width.pgm", pnm("P5", 0, 4, 255, []))
out("image", "seed-maxval-65536.pgm", pnm("P5", 1, 1, 65536, [1, 2]))
out("image", "seed-long-number.pgm", b"P5 1234567890123 1 255\n\x00")
out("image", "seed-header-only.pgm", b"P5\n")
out("image", "seed-garbage", bytes(range(256))[::7] * 3)

# ---- tum: rgb.txt NUL depth.txt
rgb = "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n" + "".join(
    "1305031102.%06d rgb/1305031102.%06d.png\n" % (t, t) for t in (175304, 211214, 243362, 275326))
depth = "# depth maps\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n" + "".join(
    "1305031102.%06d depth/1305031102.%06d.png\n" % (t, t) for t in (160407, 194330, 226738, 262886, 295279))
out("tum", "seed-freiburg1-xyz.txt", rgb + "\0" + depth)
out("tum", "seed-crlf-shuffled.txt", "2.5 c.png\r\n1.0 a.png\r\n  # c\r\n\r\n1.5 b.png\r\n\0" "1.49 d1.png\n2.51 d2.png\n0.99 d0.png\n1.2 dx.png")
out("tum", "seed-no-nul-halves.txt", "10.00 a.png\n10.01 b.png\n10.02 x.png\n10.03 y.png\n")
out("tum", "seed-ties.txt", "1.00 a\n1.02 b\n1.04 c\n\0" "1.01 p\n1.03 q\n1.05 r\n")
out("tum", "seed-bad-lines.txt", "1.0 a.png extra\n1e5 b.png\n1.0 ../up.png\n\0" "1.0 a.png\n1.0 a.png\n/abs 1\n.\n")

# ---- sun: intrinsics.txt
out("sun", "seed-kv1.txt", "520.532000 0.000000 277.925800 \n0.000000 520.744400 215.115000 \n0.000000 0.000000 1.000000 \n")
out("sun", "seed-realsense.txt", "691.584229 0 362.777557\n0 691.584229 264.750000\n0 0 1\n")
out("sun", "seed-bad.txt", "1 0 2 0 1 2 0 1 1\n")
out("sun", "seed-nonnumber.txt", "5.2e2 0 inf 0 0x1p9 nan 0 0 1 1\n")

# ---- spec: /frames/cloud lines and depth encodings
cam = {"fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480}
specs = {
    "seed-tum.json": {"depth": "/data/tum/depth/1.png", "color": "/data/tum/rgb/1.png",
                      "depth_encoding": {"kind": "scale", "depth_scale": 5000.0}, "camera": cam},
    "seed-sun.json": {"depth": "d.png", "color": "c.jpg",
                      "depth_encoding": {"kind": "sun", "depth_scale": 1000.0, "min_depth": 0.2, "max_depth": 8.0},
                      "camera": dict(cam, width=730, height=530, cx=364.0)},
    "seed-nyu-mat.json": {"mat": "/data/nyu.mat", "index": 3, "mat_depth": "depths", "mat_color": "images",
                          "depth_encoding": {"kind": "metres"}, "camera": cam},
    "seed-nyu-raw.json": {"depth": "raw.pgm", "depth_encoding": {"kind": "nyu_raw", "swap_bytes": True}},
    "seed-encoding-only.json": {"kind": "sun", "depth_scale": 1000, "swap_bytes": False, "min_depth": 0, "max_depth": 10},
    "seed-bad-both.json": {"depth": "a.png", "mat": "b.mat", "index": -1, "camera": {"width": 0}},
}
for name, j in specs.items():
    out("spec", name, json.dumps(j, separators=(",", ":")))
out("spec", "seed-big-numbers.json", '{"depth":"a.png","camera":{"fx":1e308,"width":2147483647},'
                                     '"depth_encoding":{"depth_scale":1e-300,"max_depth":1e400}}')

# ---- manifest: the image-frame keys (depth, color, mat, index, camera, objects, depth_encoding)
classes = [{"code": "CR", "name": "Corridor"}, {"code": "KT", "name": "Kitchen"}]
out("manifest", "seed-image-frames.json", json.dumps({
    "semloc_manifest": 1, "name": "rgbd", "classes": classes,
    "camera": cam, "depth_encoding": {"kind": "scale", "depth_scale": 5000},
    "objects": ["Chair", "Fridge"],
    "sequences": {
        "tum": [{"id": "1305031102.175304", "depth": "depth/1.png", "color": "rgb/1.png", "timestamp": 1305031102.175304,
                 "label": "CR", "objects": ["Chair"]},
                {"id": "b", "depth": "depth/2.png", "label": "KT", "objects": [],
                 "camera": {"fx": 520.5, "fy": 521.0, "cx": 300, "cy": 200, "width": 730, "height": 530}}],
        "nyu": [{"id": "0000", "mat": "nyu.mat", "index": 0, "label": "KT", "objects": ["Fridge", "Chair"]},
                {"id": "0001", "mat": "nyu.mat", "index": 1, "label": "CR"}]}}, indent=1))
out("manifest", "seed-nyu-mat-metres.json", json.dumps({
    "semloc_manifest": 1, "name": "nyu", "classes": classes,
    "sequences": {"all": [{"id": "0000", "mat": "/data/nyu.mat", "index": 0, "label": "CR"}]}}))
out("manifest", "seed-sun-encoding.json", json.dumps({
    "semloc_manifest": 1, "name": "sun", "classes": classes,
    "depth_encoding": {"kind": "sun", "depth_scale": 1000, "min_depth": 0.1, "max_depth": 10, "swap_bytes": False},
    "sequences": {"default": [{"id": "kv1/a", "depth": "kv1/a/depth/d.png", "color": "kv1/a/image/c.jpg",
                               "camera": {"fx": 520.5, "fy": 520.7, "cx": 276.9, "cy": 214.1, "width": 561, "height": 427},
                               "label": "KT"}]}}))
out("manifest", "seed-image-frame-mistakes.json", json.dumps({
    "semloc_manifest": 1, "name": "bad", "classes": classes, "objects": ["Chair"],
    "sequences": {"s": [{"id": "a", "depth": "d.png", "index": 0, "label": "CR"},
                        {"id": "b", "mat": "m.mat", "color": "c.png", "label": "CR"},
                        {"id": "c", "mat": "m.mat", "index": -2, "label": "CR"},
                        {"id": "d", "cloud": "x.pcd", "depth": "d.png", "label": "CR", "objects": ["Sofa"]}]}}))
