#!/usr/bin/env python3
# scripts/phantom_slices.py OUT.png VOLUME.mha [VOLUME.mha ...] — the middle
# transverse (k) and sagittal (i) slices of `trusmesh phantom` volumes
# (compressed uint8 MetaImage, probe frame: j towards the probe, so the probe
# is at the bottom), side by side, as a grey PNG. Standard library only
# (docs/validation.md, "The phantom's difficulty", img/phantom-difficulty.png).
import zlib, struct, sys
def read_mha(path):
    data=open(path,'rb').read()
    i=data.index(b'ElementDataFile = LOCAL\n')+len(b'ElementDataFile = LOCAL\n')
    hdr=data[:i].decode()
    dims=[int(x) for x in [l for l in hdr.splitlines() if l.startswith('DimSize')][0].split('=')[1].split()]
    raw=zlib.decompress(data[i:])
    return dims, raw
def png(path, w, h, rows):
    def chunk(t, d): return struct.pack('>I',len(d))+t+d+struct.pack('>I',zlib.crc32(t+d)&0xffffffff)
    raw=b''.join(b'\x00'+bytes(r) for r in rows)
    open(path,'wb').write(b'\x89PNG\r\n\x1a\n'+chunk(b'IHDR',struct.pack('>IIBBBBB',w,h,8,0,0,0,0))+chunk(b'IDAT',zlib.compress(raw,6))+chunk(b'IEND',b''))
panels=[]
for p in sys.argv[2:]:
    (nx,ny,nz),raw=read_mha(p)
    k=nz//2
    tr=[[raw[(k*ny+j)*nx+i] for i in range(nx)] for j in range(ny)]
    i0=nx//2
    sg=[[raw[(kk*ny+j)*nx+i0] for kk in range(nz)] for j in range(ny)]
    panels.append((tr,sg))
H=max(len(t) for t,s in panels)
rows=[]
for y in range(H):
    r=[]
    for t,s in panels:
        r+= (t[y] if y<len(t) else [0]*len(t[0])) + [255]*3 + (s[y] if y<len(s) else [0]*len(s[0])) + [255]*6
    rows.append(r)
png(sys.argv[1], len(rows[0]), H, rows)
