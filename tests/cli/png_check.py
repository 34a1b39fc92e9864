"""Checks PNG files written by the plotting scripts: each exists, is a PNG, and has a sensible pixel
size (the IHDR chunk's width and height between MIN_PX and MAX_PX).

usage: png_check.py DIR NAME.png...   (exits 1 naming the first file that fails; the folder must
hold exactly the files named, so that a figure written under a wrong name fails too)
"""
import os
import struct
import sys

MIN_PX, MAX_PX = 400, 4000  # [pixel] a readable figure at dpi 120, not a runaway layout

folder, names = sys.argv[1], sys.argv[2:]
have = sorted(n for n in os.listdir(folder) if n.endswith(".png"))
if have != sorted(names):
    sys.exit(f"{folder}: PNG files {have}, expected {sorted(names)}")
for n in names:
    with open(os.path.join(folder, n), "rb") as f:
        head = f.read(24)
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        sys.exit(f"{n}: not a PNG")
    w, h = struct.unpack(">II", head[16:24])
    if not (MIN_PX <= w <= MAX_PX and MIN_PX <= h <= MAX_PX):
        sys.exit(f"{n}: {w} x {h} pixels, expected {MIN_PX} .. {MAX_PX} each")
print(f"{len(names)} PNG files OK")
