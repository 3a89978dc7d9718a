#!/usr/bin/env python3
"""Writes a 256^3 uint8 MetaImage for `trusmesh-studio --benchmark-reslice`
(docs/performance.md): a sphere of radius 35 mm with a bright rim in
speckle-like noise, 0.5 mm voxels, a direction matrix rotated 10 degrees
about z. Plain Python, no packages; about 20 s.

    python3 bench/make_cube_volume.py OUT.mha
"""
import random
import sys

N = 256
out = sys.argv[1] if len(sys.argv) > 1 else "cube256.mha"
random.seed(1)
noise = bytes(random.randrange(0, 40) for _ in range(1 << 16))
header = f"""ObjectType = Image
NDims = 3
BinaryData = True
BinaryDataByteOrderMSB = False
CompressedData = False
TransformMatrix = 0.98 0.17 0 -0.17 0.98 0 0 0 1
Offset = -64 -64 -64
CenterOfRotation = 0 0 0
ElementSpacing = 0.5 0.5 0.5
DimSize = {N} {N} {N}
ElementType = MET_UCHAR
ElementDataFile = LOCAL
"""
with open(out, "wb") as f:
    f.write(header.encode())
    for k in range(N):
        dz = (k - 128) ** 2
        row = bytearray(N * N)
        for j in range(N):
            dy = (j - 128) ** 2
            base = j * N
            for i in range(N):
                r2 = (i - 128) ** 2 + dy + dz
                v = 60 if r2 < 70 ** 2 else 130
                if 68 ** 2 < r2 < 72 ** 2:
                    v = 210
                row[base + i] = v + noise[(base + i + k * 977) & 0xFFFF]
        f.write(row)
print(f"{out}: {N} x {N} x {N} uint8, 0.5 mm")
