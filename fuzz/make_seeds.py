#!/usr/bin/env python3
"""Writes the fuzz targets' seed inputs (fuzz/seeds/<target>/): small valid examples of every
format each target reads, so the fuzzer starts inside the formats instead of rediscovering their
headers. Standard library only. Run: python3 fuzz/make_seeds.py"""
import json
import struct
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent / "seeds"
POINTS = [(0.01 * i, -0.02 * i, 0.7 + 0.001 * i) for i in range(8)]


def write(target, name, data):
    path = ROOT / target / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data if isinstance(data, bytes) else data.encode())


def lzf_literals(data):
    """An LZF stream of literal runs only (control byte n - 1, then n <= 32 bytes)."""
    out = bytearray()
    for i in range(0, len(data), 32):
        run = data[i:i + 32]
        out.append(len(run) - 1)
        out += run
    return bytes(out)


def ply():
    rows = "\n".join(f"{x} {y} {z}" for x, y, z in POINTS)
    write("ply", "ascii.ply", f"ply\nformat ascii 1.0\nelement vertex {len(POINTS)}\n"
          f"property float x\nproperty float y\nproperty float z\nend_header\n{rows}\n")
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(POINTS)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\nend_header\n")
    body = b"".join(struct.pack("<6f", x, y, z, 0, 0, -1) for x, y, z in POINTS)
    write("ply", "binary_normals.ply", header.encode() + body)


def pcd():
    def header(data):
        return (f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                f"WIDTH {len(POINTS)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(POINTS)}\n"
                f"DATA {data}\n").encode()
    write("pcd", "ascii.pcd", header("ascii") + "".join(f"{x} {y} {z}\n" for x, y, z in POINTS).encode())
    write("pcd", "binary.pcd", header("binary") + b"".join(struct.pack("<3f", *p) for p in POINTS))
    # binary_compressed: the fields one after another (all x, all y, all z), LZF, sizes first.
    soa = b"".join(struct.pack(f"<{len(POINTS)}f", *(p[k] for p in POINTS)) for k in range(3))
    packed = lzf_literals(soa)
    write("pcd", "compressed.pcd",
          header("binary_compressed") + struct.pack("<II", len(packed), len(soa)) + packed)


def lzf():
    text = b"graspd graspd graspd " * 4
    write("lzf", "literals", struct.pack("<I", len(text)) + lzf_literals(text))
    # A back reference: 3 literals, then 6 + 2 = 8 bytes copied from 2 + 1 = 3 bytes back.
    write("lzf", "backref", struct.pack("<I", 11) + bytes([2]) + b"abc" + bytes([6 << 5, 2]))


def png16(width, height, values):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\x00" + b"".join(struct.pack(">H", values[r * width + c]) for c in range(width))
                   for r in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 16, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def depth():
    # Flags byte: encoding (0 png16, 1 16UC1, 2 32FC1) + 4 for plumb_bob + 8 for big-endian;
    # then width, height and the row step (0: packed).
    w, h = 4, 3
    head = lambda flags, step=0: bytes([flags]) + struct.pack("<HHH", w, h, step)
    values = [700 + i for i in range(w * h)]
    write("depth", "png16", head(0) + png16(w, h, values))
    write("depth", "u16", head(1) + struct.pack(f"<{w * h}H", *values))
    write("depth", "u16_be_padded", head(1 + 8, 2 * w + 2)
          + b"".join(struct.pack(f">{w}H", *values[r * w:(r + 1) * w]) + b"\0\0" for r in range(h)))
    write("depth", "f32_distorted", head(2 + 4) + struct.pack(f"<{w * h}f", *[0.7 + 0.001 * i for i in range(w * h)]))


def pointcloud2():
    # Header: width, height, point_step, row_step (u16 each), flags (1: big-endian), then
    # x, y, z as (offset, datatype) byte pairs; the rest is data.
    w, h, step = 4, 2, 32
    head = struct.pack("<HHHHB", w, h, step, w * step, 0) + bytes([0, 7, 4, 7, 8, 7])
    body = b"".join(struct.pack("<3f4xf12x", x, y, z, 0.5) for x, y, z in POINTS)
    write("pointcloud2", "xyzrgb", head + body)
    head64 = struct.pack("<HHHHB", 8, 1, 24, 8 * 24, 1) + bytes([16, 8, 0, 8, 8, 8])
    body64 = b"".join(struct.pack(">ddd", y, z, x) for x, y, z in POINTS)
    write("pointcloud2", "f64_big_endian", head64 + body64)


def stl():
    tri = [(0, 0, 0), (0.01, 0, 0), (0, 0.01, 0)]
    write("stl", "ascii.stl", "solid t\nfacet normal 0 0 1\nouter loop\n"
          + "".join(f"vertex {x} {y} {z}\n" for x, y, z in tri) + "endloop\nendfacet\nendsolid t\n")
    write("stl", "binary.stl", b"\x00" * 80 + struct.pack("<I", 1)
          + struct.pack("<12fH", 0, 0, 1, *[c for v in tri for c in v], 0))


def rest_requests():
    pts = [list(p) for p in POINTS]
    pose = [1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0.1, 0, 0, 0, 1]
    write("rest_requests", "plan", b"\x00" + json.dumps(
        {"cloud": {"points": pts}, "planner": "geometric", "task": {"kind": "pick"}, "max_grasps": 5}).encode())
    write("rest_requests", "evaluate", b"\x01" + json.dumps({
        "grasps": [{"pose": pose, "width": 0.05, "score": 1.0}],
        "scene": {"objects": [{"shape": {"kind": "box", "half_extents": [0.02, 0.03, 0.04]},
                               "pose": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.04, 0, 0, 0, 1]}],
                  "table": {"normal": [0, 0, 1], "d": 0}}}).encode())
    write("rest_requests", "register", b"\x02" + json.dumps(
        {"cloud": {"points": pts}, "model_cloud": {"points": pts, "normals": [[0, 0, -1]] * len(pts)},
         "no_table": True, "seed": 1}).encode())


for make in (ply, pcd, lzf, depth, pointcloud2, stl, rest_requests):
    make()
