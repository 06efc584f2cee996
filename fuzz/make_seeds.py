#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets (fuzz/corpus/<target>/), a few tiny valid files per
reader, hand-packed with the standard library so that each format's branches have a starting
point: ASCII and binary encodings, optional attributes, compressed blocks.

    fuzz/make_seeds.py                       # rewrites fuzz/corpus (commit the result)
    INSPECT3D=build/inspect3d fuzz/make_seeds.py   # also manifests written by `simulate`

Manifests need frames equal to make_frames(sequence), so they are taken from `inspect3d simulate`
(one per pattern family, 8x6 camera, 16x8 projector) when $INSPECT3D names a CLI, plus the real
SLStudio manifest from data/real; without $INSPECT3D the existing manifest seeds are kept.
"""
import json
import math
import os
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = pathlib.Path(__file__).resolve().parent
CORPUS = ROOT / "corpus"
FAMILIES = ["phase_shift", "multi_frequency", "gray_code", "gray_phase", "strip_edge",
            "line_shift", "stereo_phase"]


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data.encode() if isinstance(data, str) else data)


def ply_seeds():
    put("ply", "ascii_organized_attributes.ply", """ply
format ascii 1.0
comment organized 2x2 grid with every attribute the reader maps
obj_info inspect3d_grid 2 2
element vertex 4
property float x
property float y
property float z
property float nx
property float ny
property float nz
property uchar red
property uchar green
property uchar blue
property uchar valid
property float deviation
end_header
0 0 1 0 0 1 255 0 0 1 0.5
1 0 1 0 0 1 0 255 0 1 -0.25
0 1 1.5 0 0 1 0 0 255 0 nan
1 1 2e1 0 0 -1 10 20 30 1 1e-3
""")
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    body = b"".join(struct.pack("<fff", *v) for v in verts)
    for f in [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]:
        body += struct.pack("<B3i", 3, *f)
    put("ply", "binary_le_tetrahedron.ply", b"""ply
format binary_little_endian 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
""" + body)
    body = b"".join(struct.pack(">dddBBB", *v, 9, 99, 199) for v in verts)
    body += struct.pack(">B4I", 4, 0, 1, 3, 2) + struct.pack(">B3I", 3, 1, 2, 3)
    body += struct.pack(">ii", 0, 3)
    put("ply", "binary_be_quad_colors_edge.ply", b"""ply
format binary_big_endian 1.0
element vertex 4
property double x
property double y
property double z
property uchar diffuse_red
property uchar diffuse_green
property uchar diffuse_blue
element face 2
property list uchar uint vertex_index
element edge 1
property int vertex1
property int vertex2
end_header
""" + body)
    put("ply", "ascii_mesh_pentagon.ply", """ply
format ascii 1.0
element vertex 5
property float32 x
property float32 y
property float32 z
property int16 label
element face 1
property list uint8 int32 vertex_indices
end_header
0 0 0 1
1 0 0 2
1.3 1 0 3
0.5 1.6 0 -4
-0.3 1 0 5
5 0 1 2 3 4
""")


def pcd_header(fields, sizes, types, counts, width, height, data, version="0.7"):
    lines = [f"# .PCD v{version} - Point Cloud Data file format", f"VERSION {version}",
             "FIELDS " + " ".join(fields), "SIZE " + " ".join(map(str, sizes)),
             "TYPE " + " ".join(types), "COUNT " + " ".join(map(str, counts)),
             f"WIDTH {width}", f"HEIGHT {height}", "VIEWPOINT 0 0 0 1 0 0 0",
             f"POINTS {width * height}", f"DATA {data}"]
    return ("\n".join(lines) + "\n").encode()


def lzf_compress(data):
    """Greedy LZF (liblzf's format): literal runs of <= 32 bytes, back references of 3-264."""
    out, lit, i, last = bytearray(), bytearray(), 0, {}

    def flush():
        for k in range(0, len(lit), 32):
            chunk = lit[k:k + 32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
        lit.clear()

    while i < len(data):
        key = bytes(data[i:i + 3])
        ref = last.get(key) if len(key) == 3 else None
        last[key] = i
        if ref is not None and i - ref - 1 < 8192:
            n = 3
            while i + n < len(data) and n < 264 and data[ref + n] == data[i + n]:
                n += 1
            flush()
            off, ln = i - ref - 1, n - 2
            if ln < 7:
                out.append((ln << 5) | (off >> 8))
            else:
                out.extend([(7 << 5) | (off >> 8), ln - 7])
            out.append(off & 0xFF)
            i += n
        else:
            lit.append(data[i])
            i += 1
    flush()
    return bytes(out)


def pcd_seeds():
    rgb = struct.unpack("<f", struct.pack("<I", 0x00FF8040))[0]
    put("pcd", "ascii_xyz_rgb.pcd", pcd_header(["x", "y", "z", "rgb"], [4] * 4, "FFFF",
                                               [1] * 4, 3, 1, "ascii") +
        f"0 0 0 {rgb!r}\n1.5 -2 3e-2 {rgb!r}\n0.25 0.5 0.75 0\n".encode())
    put("pcd", "ascii_organized_nan_v05.pcd",
        pcd_header(["x", "y", "z", "intensity"], [4] * 4, "FFFF", [1] * 4, 2, 2, "ascii",
                   version=".5") + b"0 0 1 10\nnan nan nan 0\n1 1 1 3\n0 1 1 7\n")
    fields = ["x", "y", "z", "normal_x", "normal_y", "normal_z", "_", "label", "hist"]
    sizes, types, counts = [4] * 6 + [1, 2, 8], "FFFFFFUUF", [1] * 6 + [3, 1, 2]
    points = [(0, 0, 0, 0, 0, 1, 1, 2.0, -1.0), (1, 2, 3, 1, 0, 0, 65535, 0.5, 1e300)]
    body = b"".join(struct.pack("<6f3xH2d", *p) for p in points)
    put("pcd", "binary_normals_padding_counts.pcd",
        pcd_header(fields, sizes, types, counts, 2, 1, "binary") + body)
    xs = [(i * 0.5, i * 0.25, 1.0) for i in range(24)]
    cols = [0x00102030 + i for i in range(24)]
    soa = b"".join(struct.pack("<24f", *[p[k] for p in xs]) for k in range(3))
    soa += struct.pack("<24I", *cols)
    comp = lzf_compress(soa)
    put("pcd", "binary_compressed_xyz_rgba.pcd",
        pcd_header(["x", "y", "z", "rgba"], [4] * 4, "FFFU", [1] * 4, 24, 1,
                   "binary_compressed") + struct.pack("<II", len(comp), len(soa)) + comp)


def stl_seeds():
    put("stl", "ascii_square.stl", """solid square
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 1 1 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 1 0
      vertex 0 1 0
    endloop
  endfacet
endsolid square
""")
    tris = [((0, 0, 1), (0, 0, 0), (1, 0, 0), (1, 1, 0)),
            ((0, 0, 1), (0, 0, 0), (1, 1, 0), (0, 1, 0)),
            ((0, -1, 0), (0, 0, 0), (0, 0, 1), (1, 0, 0))]
    body = (b"binary seed" + b" " * 69 + struct.pack("<I", len(tris)) +
            b"".join(struct.pack("<12fH", *[c for v in t for c in v], 0) for t in tris))
    put("stl", "binary_three_triangles.stl", body)


def obj_seeds():
    put("obj", "quad_and_triangle.obj", """# tiny OBJ: v/vt/vn faces, a quad, groups
mtllib none.mtl
o quad
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1 0.2 0.4 0.6
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
g bottom
usemtl grey
s 1
f 1/1/1 2/2/1 3/3/1 4/1/1
g top
f -5//1 -4//1 -1//1
l 1 5
""")
    put("obj", "unused_vertices.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nf 1 2 3\n")


def mat_element(mtype, payload, small=False):
    if small and len(payload) <= 4:
        return struct.pack("<I", (len(payload) << 16) | mtype) + payload.ljust(4, b"\0")
    data = struct.pack("<II", mtype, len(payload)) + payload
    return data if mtype == 15 else data + b"\0" * (-len(data) % 8)  # miCOMPRESSED: exact


def mat_matrix(mx_class, flags, dims, name, real_part):
    return mat_element(14, mat_element(6, struct.pack("<II", mx_class | flags, 0)) +
                       mat_element(5, struct.pack(f"<{len(dims)}i", *dims)) +
                       mat_element(1, name.encode(), small=True) + real_part)


def mat_seeds():
    header = b"MATLAB 5.0 MAT-file, written by inspect3d fuzz/make_seeds.py".ljust(116)
    header += b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    xyz = mat_matrix(6, 0, [2, 3], "xyz", mat_element(9, struct.pack("<6d", 1.5, -2, math.nan,
                                                                     4, 5e300, 6)))
    small = mat_matrix(6, 0, [1, 1], "c", mat_element(2, b"\xc8", small=True))
    logical = mat_matrix(9, 0x200, [2, 2], "mask", mat_element(2, b"\0\1\1\0"))
    put("mat", "plain_double_uint8_logical.mat", header + xyz + small + logical)
    pages = mat_matrix(6, 0, [2, 2, 2], "xyz", mat_element(3, struct.pack("<8h", *range(-4, 4))))
    put("mat", "compressed_3d_int16.mat",
        header + mat_element(15, zlib.compress(pages)) + mat_element(15, zlib.compress(small)))


def npy(shape, values):
    header = "{'descr': '<f4', 'fortran_order': False, 'shape': (%s), }" % (
        ", ".join(map(str, shape)) + ("," if len(shape) == 1 else ""))
    header = header.ljust(64 - 10 - 1) + "\n"
    return (b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() +
            struct.pack(f"<{len(values)}f", *values))


def npy_seeds():
    put("npy", "depth_2x3.npy", npy([2, 3], [1, 2, math.nan, 4, 5, 6]))
    put("npy", "xyz_2x2x3.npy", npy([2, 2, 3], [float(i) for i in range(12)]))
    put("npy", "vector_4.npy", npy([4], [0.5, -1, math.inf, 0]))


def tiny_rig():
    eye = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    return {
        "units": "mm", "ambient": 0.05,
        "cameras": [{"name": "cam0", "width": 8, "height": 6,
                     "K": [[10, 0, 3.5], [0, 10, 2.5], [0, 0, 1]],
                     "distortion": [0.01, 0, 0, 0, 0], "R": eye, "t": [0, 0, 150],
                     "lens": {"focal_length_mm": 25, "f_number": 11, "focus_distance_mm": 150,
                              "pixel_pitch_mm": 0.0068},
                     "sensor": {"bits": 12, "exposure_ms": 10, "gain": 1, "gamma": 1}}],
        "projector": {"name": "projector", "width": 16, "height": 8,
                      "K": [[20, 0, 7.5], [0, 20, 3.5], [0, 0, 1]],
                      "distortion": [0, 0, 0, 0, 0], "R": eye, "t": [50, 0, 150],
                      "bits": 8, "brightness": 1.0, "black_level": 0.0}}


def rig_seeds():
    rig = tiny_rig()
    put("rig", "tiny_one_camera.json", json.dumps(rig, separators=(",", ":")))
    two = json.loads(json.dumps(rig))
    cam1 = dict(two["cameras"][0], name="cam1", t=[-40, 0, 150])
    cam1["sensor"] = {"bits": 16, "shot_noise": False, "read_noise_e": 0}
    two["cameras"].append(cam1)
    two["projector"]["calibrated"] = False
    put("rig", "two_cameras_uncalibrated_projector.json", json.dumps(two, separators=(",", ":")))


def sequences():
    s = {"projector_width": 16, "projector_height": 8}
    return {
        "phase_shift": dict(s, family="phase_shift", axes=["x"], steps=3, periods_px=[16]),
        "multi_frequency": dict(s, family="multi_frequency", axes=["x", "y"], steps=4,
                                periods_px=[4, 16], unwrap="heterodyne"),
        "gray_code": dict(s, family="gray_code", axes=["x", "y"], complements=True,
                          references=True),
        "gray_phase": dict(s, family="gray_phase", axes=["x"], steps=4, periods_px=[4],
                           stripe_px=4, complements=False),
        "strip_edge": dict(s, family="strip_edge", axes=["y"], strip_width_px=4, gray_bits=2),
        "line_shift": dict(s, family="line_shift", axes=["x"], line_period_px=6,
                           line_width_px=2),
        "stereo_phase": dict(s, family="stereo_phase", axes=["x"], steps=3, periods_px=[5.5]),
    }


def sequence_seeds():
    for family, seq in sequences().items():
        doc = {"sequence": seq} if family in ("gray_code", "strip_edge") else seq
        put("sequence", family + ".json", json.dumps(doc, separators=(",", ":")))


def manifest_seeds(cli):
    real = ROOT.parent / "data/real/slstudio-skull_3ps/manifest.json"
    put("manifest", "real_slstudio_phase_shift.json",
        json.dumps(json.loads(real.read_text()), separators=(",", ":")))
    with tempfile.TemporaryDirectory() as tmp:
        rig = pathlib.Path(tmp) / "rig.json"
        rig.write_text(json.dumps(tiny_rig()))
        for family, seq in sequences().items():
            seq_file = pathlib.Path(tmp) / (family + ".json")
            seq_file.write_text(json.dumps({"sequence": seq}))
            out = pathlib.Path(tmp) / family
            subprocess.run([cli, "simulate", "--scene", "plane", "--rig", str(rig), "--sequence",
                            str(seq_file), "--rays-per-pixel", "1", "--threads", "1", "-o",
                            str(out)], check=True, stdout=subprocess.DEVNULL)
            m = json.loads((out / "manifest.json").read_text())
            m.pop("info", None)  # simulator settings: free-form, not validated
            put("manifest", family + ".json", json.dumps(m, separators=(",", ":")))


def main():
    for target in ["ply", "pcd", "stl", "obj", "mat", "npy", "rig", "sequence"]:
        shutil.rmtree(CORPUS / target, ignore_errors=True)
    ply_seeds(), pcd_seeds(), stl_seeds(), obj_seeds(), mat_seeds(), npy_seeds()
    rig_seeds(), sequence_seeds()
    cli = os.environ.get("INSPECT3D")
    if cli:
        shutil.rmtree(CORPUS / "manifest", ignore_errors=True)
        manifest_seeds(cli)
    elif not (CORPUS / "manifest").is_dir():
        sys.exit("no manifest seeds: set INSPECT3D to an inspect3d CLI")


if __name__ == "__main__":
    main()
