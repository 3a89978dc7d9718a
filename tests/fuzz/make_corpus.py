#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (tests/fuzz/corpus/<target>/), a few small
valid and nearly-valid files per reader. The files are committed; run this
only to regenerate them (python3, standard library only):
    python3 tests/fuzz/make_corpus.py
"""
import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
SCHEMA = ("https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/"
          "Markups/Resources/Schema/markups-schema-v1.0.3.json#")


def put(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def ring(z, n=6, r=10.0):
    return [[round(r * math.cos(2 * math.pi * i / n), 6), round(r * math.sin(2 * math.pi * i / n), 6), z]
            for i in range(n)]


# --- sessions ---------------------------------------------------------------
put("session", "minimal.json", '{"format": "trusmesh.session", "version": 1, "contours": []}\n')
full = {
    "format": "trusmesh.session", "version": 1, "units": "mm",
    "image": {"path": "case01/trus.mha", "sha256": "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08",
              "vendor": {"probe": "BK 8848"}},
    "display": {"window": 200, "level": 90.5},
    "contours": [
        {"id": 1, "closed": True, "plane": {"origin": [0, 0, 5], "normal": [0, 0, 2]}, "points": ring(5.0)},
        {"closed": False, "points": [[1e-3, -2.5, 7], [3.25, 4e2, 7.125], [-0.0, 1, 7]], "note": "partial"},
        {"id": 7, "points": [[1, 2, 3], [4, 5, 6]]},
    ],
    "fit": {"resolution": 8, "levels": 1, "normal_spring": 1.0, "tangential_spring": 0.5, "external_spring": 2,
            "sample_spacing_mm": 0.5, "tolerance_mm": 0.01, "max_iterations": 500, "robust": True,
            "robust_scale_mm": 1.5, "consensus_window_mm": 5, "future_option": [1, 2]},
    "future": {"nested": [None, True, "x"]},
}
put("session", "full.json", json.dumps(full, indent=2) + "\n")
put("session", "uncertainty.json", json.dumps({
    "format": "trusmesh.session", "version": 1, "uncertainty_mm": 0.75,
    "contours": [
        {"id": 2, "closed": True, "uncertainty_mm": 0, "points": ring(1.0)},
        {"id": 5, "uncertainty_mm": 1.25, "points": [[1, 2, 3], [4, 5, 6]]},
        {"id": 6, "points": [[0, 1, 2], [3, 4, 5]]},
    ],
}, indent=2) + "\n")
put("session", "newer-version.json", '{"format": "trusmesh.session", "version": 2, "contours": []}')
put("session", "bad-point.json",
    '{"format": "trusmesh.session", "version": 1, "contours": [{"id": 1, "points": [[0, 0, 0], [1, 2]]}]}')
put("session", "syntax-error.json", '{"format": "trusmesh.session", "version": 1, "contours": [{"points": [[0, 0, NaN]')

# --- Slicer markups -----------------------------------------------------------


def control_points(points, prefix, undefined=()):
    out = []
    for i, p in enumerate(points):
        cp = {"id": str(i + 1), "label": "%s-%d" % (prefix, i + 1), "description": "", "associatedNodeID": "",
              "position": p, "orientation": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0],
              "selected": True, "locked": False, "visibility": True, "positionStatus": "defined"}
        if i in undefined:
            cp["position"] = ""
            cp["positionStatus"] = "undefined"
        out.append(cp)
    return out


def markup(kind, system, points, prefix, **extra):
    m = {"type": kind, "coordinateSystem": system, "coordinateUnits": "mm", "locked": False,
         "fixedNumberOfControlPoints": False, "labelFormat": "%N-%d", "lastUsedControlPointNumber": len(points),
         "controlPoints": control_points(points, prefix, extra.pop("undefined", ())),
         "measurements": [{"name": "length", "enabled": True, "value": 62.8, "units": "mm", "printFormat": "%-#4.4g%s"}],
         "display": {"visibility": True, "opacity": 1.0, "color": [0.4, 1.0, 1.0], "glyphType": "Sphere3D"}}
    m.update(extra)
    return m


put("markups", "closed-lps.mrk.json",
    json.dumps({"@schema": SCHEMA, "markups": [markup("ClosedCurve", "LPS", ring(12.5), "CC")]}, indent=4))
put("markups", "open-ras-undefined.mrk.json",
    json.dumps({"@schema": SCHEMA, "markups": [markup("Curve", "RAS", ring(-3.0, 5), "OC", undefined=(2,))]}, indent=4))
put("markups", "two-curves-trusmesh.mrk.json", json.dumps({"@schema": SCHEMA, "markups": [
    markup("Curve", "LPS", ring(1.0, 4), "C", trusmesh={"contour_id": 3, "plane": {"origin": [0, 0, 1], "normal": [0, 0, 1]}}),
    markup("ClosedCurve", "ras", ring(2.0, 4), "D", coordinateUnits=["mm", "UCUM", "millimeter"]),
]}))
put("markups", "fiducial.mrk.json",
    '{"@schema": "%s", "markups": [{"type": "Fiducial", "coordinateSystem": "LPS", "controlPoints": '
    '[{"label": "F-1", "position": [-53.4, -73.3, 0.0]}]}]}' % SCHEMA)
put("markups", "schema-v2.mrk.json", '{"@schema": "markups-schema-v2.0.0.json#", "markups": []}')

# --- meshes: a tetrahedron (and a quad) -----------------------------------------
V = [(0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (0.0, 10.0, 0.0), (0.0, 0.0, 10.0)]
T = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def stl_ascii():
    s = "solid tetra SPACE=RAS\n"
    for t in T:
        s += " facet normal 0 0 0\n  outer loop\n"
        for i in t:
            s += "   vertex %g %g %g\n" % V[i]
        s += "  endloop\n endfacet\n"
    return s + "endsolid tetra\n"


def stl_binary(header=b"trusmesh fuzz seed, SPACE=LPS"):
    b = header.ljust(80, b" ") + struct.pack("<I", len(T))
    for t in T:
        b += struct.pack("<3f", 0, 0, 0)
        for i in t:
            b += struct.pack("<3f", *V[i])
        b += b"\0\0"
    return b


put("mesh_stl", "ascii.stl", stl_ascii())
put("mesh_stl", "binary.stl", stl_binary())
put("mesh_stl", "binary-count-lies.stl", stl_binary()[:80] + struct.pack("<I", 1000) + stl_binary()[84:])

obj = "# trusmesh fuzz seed\n# SPACE=LPS\n" + "".join("v %g %g %g\n" % v for v in V)
obj += "vt 0 0\nvn 0 0 1\n" + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in T)
put("mesh_obj", "tetra.obj", obj)
put("mesh_obj", "slashes-negative.obj",
    "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nvt 0 0\nvn 0 0 1\n"
    "f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 -1//1\nl 1 2\ng rest\nusemtl none\nf 1 2\n")


def ply_header(fmt, vtype="double", extra=""):
    return ("ply\nformat %s 1.0\ncomment SPACE=LPS\nelement vertex %d\nproperty %s x\nproperty %s y\nproperty %s z\n%s"
            "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
            % (fmt, len(V), vtype, vtype, vtype, extra, len(T)))


ply_a = ply_header("ascii", "float") + "".join("%g %g %g\n" % v for v in V)
ply_a += "".join("3 %d %d %d\n" % t for t in T)
put("mesh_ply", "ascii.ply", ply_a)
ply_le = ply_header("binary_little_endian").encode() + b"".join(struct.pack("<3d", *v) for v in V)
ply_le += b"".join(struct.pack("<B3i", 3, *t) for t in T)
put("mesh_ply", "binary-le.ply", ply_le)
ply_be = ply_header("binary_big_endian", "float", "property uchar red\n").encode()
ply_be += b"".join(struct.pack(">3fB", *v, 200) for v in V) + b"".join(struct.pack(">B3i", 3, *t) for t in T)
put("mesh_ply", "binary-be-colour.ply", ply_be)


# --- VTP ---------------------------------------------------------------------
def vtp_ascii():
    pts = " ".join("%g %g %g" % v for v in V)
    conn = " ".join("%d %d %d" % t for t in T)
    offs = " ".join(str(3 * (i + 1)) for i in range(len(T)))
    return ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">\n'
            '  <PolyData>\n    <FieldData>\n      <Array type="String" Name="SPACE" NumberOfTuples="1" format="ascii">\n'
            '        82 65 83 0\n      </Array>\n    </FieldData>\n'
            '    <Piece NumberOfPoints="%d" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="%d">\n'
            '      <Points>\n        <DataArray type="Float64" NumberOfComponents="3" format="ascii">%s</DataArray>\n      </Points>\n'
            '      <Polys>\n        <DataArray type="Int64" Name="connectivity" format="ascii">%s</DataArray>\n'
            '        <DataArray type="Int64" Name="offsets" format="ascii">%s</DataArray>\n      </Polys>\n'
            '    </Piece>\n  </PolyData>\n</VTKFile>\n' % (len(V), len(T), pts, conn, offs))


def vtp_binary(compress):
    arrays = [("Float64", 'NumberOfComponents="3"', b"".join(struct.pack("<3d", *v) for v in V), "Points"),
              ("Int64", 'Name="connectivity"', b"".join(struct.pack("<3q", *t) for t in T), "conn"),
              ("Int64", 'Name="offsets"', b"".join(struct.pack("<q", 3 * (i + 1)) for i in range(len(T))), "offs")]
    enc = []
    for _, _, raw, _ in arrays:
        if compress:
            z = zlib.compress(raw)
            head = struct.pack("<4I", 1, len(raw), len(raw), len(z))
            enc.append(base64.b64encode(head).decode() + base64.b64encode(z).decode())
        else:
            enc.append(base64.b64encode(struct.pack("<I", len(raw)) + raw).decode())
    comp = ' compressor="vtkZLibDataCompressor"' if compress else ""
    da = lambda k: '<DataArray type="%s" %s format="binary">%s</DataArray>' % (arrays[k][0], arrays[k][1], enc[k])
    return ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32"%s>\n'
            '<PolyData><Piece NumberOfPoints="%d" NumberOfPolys="%d">\n<Points>%s</Points>\n<Polys>%s\n%s</Polys>\n'
            '</Piece></PolyData></VTKFile>\n' % (comp, len(V), len(T), da(0), da(1), da(2)))


def vtp_appended():
    blocks = [b"".join(struct.pack("<3d", *v) for v in V), b"".join(struct.pack("<3q", *t) for t in T),
              b"".join(struct.pack("<q", 3 * (i + 1)) for i in range(len(T))), b"LPS\0"]
    offsets, data = [], b""
    for b in blocks:
        offsets.append(len(data))
        data += struct.pack("<Q", len(b)) + b
    xml = ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
           '<PolyData><FieldData><Array type="String" Name="SPACE" NumberOfTuples="1" format="appended" offset="%d"/>'
           '</FieldData>\n<Piece NumberOfPoints="%d" NumberOfPolys="%d">\n'
           '<Points><DataArray type="Float64" NumberOfComponents="3" format="appended" offset="%d"/></Points>\n'
           '<Polys><DataArray type="Int64" Name="connectivity" format="appended" offset="%d"/>\n'
           '<DataArray type="Int64" Name="offsets" format="appended" offset="%d"/></Polys>\n'
           '</Piece></PolyData>\n<AppendedData encoding="raw">\n_'
           % (offsets[3], len(V), len(T), offsets[0], offsets[1], offsets[2]))
    return xml.encode() + data + b"\n</AppendedData>\n</VTKFile>\n"


put("mesh_vtp", "ascii.vtp", vtp_ascii())
put("mesh_vtp", "binary-base64.vtp", vtp_binary(False))
put("mesh_vtp", "binary-zlib.vtp", vtp_binary(True))
put("mesh_vtp", "appended-raw.vtp", vtp_appended())
