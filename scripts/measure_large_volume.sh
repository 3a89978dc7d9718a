#!/usr/bin/env bash
# Peak memory of reading a 512 x 512 x 400 uint16 volume (200 MB, generated
# here, not committed) with `trusmesh info`: docs/performance.md, "Large volumes".
#   TRUSMESH=build/app/trusmesh (default)   TMP=/tmp (where the 200 MB file goes)
set -euo pipefail
cd "$(dirname "$0")/.."
TRUSMESH=${TRUSMESH:-build/app/trusmesh}
TMP=${TMP:-/tmp}
file="$TMP/trusmesh_large_volume.mha"
{
  printf 'ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n'
  printf 'CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n'
  printf 'ElementSpacing = 0.2 0.2 0.25\nDimSize = 512 512 400\nElementType = MET_USHORT\nElementDataFile = LOCAL\n'
  head -c $((512 * 512 * 400 * 2)) /dev/urandom
} > "$file"
bytes=$(stat -c %s "$file")
/usr/bin/time -v "$TRUSMESH" info "$file" > /dev/null 2> "$file.time"
peak_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$file.time")
rm -f "$file" "$file.time"
awk -v kb="$peak_kb" -v b="$bytes" 'BEGIN { printf "file %.1f MB, peak RSS %.1f MB = %.2f x the file\n", b / 1e6, kb * 1024 / 1e6, kb * 1024 / b }'
