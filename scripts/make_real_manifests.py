#!/usr/bin/python3
"""Writes inspect3d capture manifests for the real structured-light sets in ../shared/data.

The manifests live in data/real/<set>/manifest.json and refer to the frames by paths relative to
their own directory (../../../../shared/data/... from the repository), so the repository carries
no image data. Facts (frame orders, calibration conventions, the camera-name swap of the statue
set) are from ../shared/data/README.md. Run from the repository root:
    /usr/bin/python3 scripts/make_real_manifests.py   (Debian python3 with python3-opencv)

For users, `inspect3d capture import` replaces this script: it writes such a manifest for any
folder of frames from the folder, a sequence and a calibration file (docs/capture-format.md
section 4.3 gives the commands for these sets). tests/apps/capture_import_cli_test.cpp checks
that the command rebuilds the statue and SLStudio skull manifests written here (rig geometry,
sequence, frame formulas, bit depth, files); the one difference is the "sensor": {"bits": 8}
block this script gives every camera, which no calibration file states. The script is kept
because the repository's statue and skull manifests come from it (the procam and SLStudio
calibration manifests in data/real, with nominal rigs, were written otherwise).
"""
import json
import math
import os
import sys

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "structured-light"))


def rel(manifest_dir, path):
    return os.path.relpath(path, manifest_dir)


def camera(name, K, dist, R, t, w, h):
    return {"name": name, "width": w, "height": h, "K": np.asarray(K, float).tolist(),
            "distortion": [float(v) for v in np.asarray(dist, float).ravel()[:5]],
            "R": np.asarray(R, float).tolist(), "t": [float(v) for v in np.asarray(t, float).ravel()],
            "sensor": {"bits": 8}}


def gray_frames(axis, bits, stripe, complements):
    frames = []
    for b in range(bits - 1, -1, -1):
        frames.append({"kind": "gray_bit", "axis": axis, "bit": b, "stripe_px": stripe,
                       "role": f"gray {axis} bit{b}"})
        if complements:
            frames.append({"kind": "gray_bit", "axis": axis, "bit": b, "stripe_px": stripe,
                           "inverted": True, "role": f"gray {axis} bit{b} inv"})
    return frames


def sinusoids(axis, period, steps):
    return [{"kind": "sinusoid", "axis": axis, "period_px": period,
             "phase_rad": 2 * math.pi * k / steps, "role": f"ps {axis} p{period} k{k}"}
            for k in range(steps)]


def write(set_name, manifest):
    out_dir = os.path.join(ROOT, "data", "real", set_name)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    print("wrote", os.path.join("data", "real", set_name, "manifest.json"))


def statue():
    src = os.path.join(SHARED, "statue")
    fs = cv2.FileStorage(os.path.join(src, "calibrationParameters.yml"), cv2.FILE_STORAGE_READ)
    K1, d1 = fs.getNode("cam1_intrinsics").mat(), fs.getNode("cam1_distorsion").mat()
    K2, d2 = fs.getNode("cam2_intrinsics").mat(), fs.getNode("cam2_distorsion").mat()
    R, T = fs.getNode("R").mat(), fs.getNode("T").mat()
    # The files are swapped relative to the calibration (README section 1): pattern_cam1 is
    # calibration camera 2 and pattern_cam2 is calibration camera 1, so X_pcam1 = R X_pcam2 + T.
    # World = pattern_cam2's frame.
    cams = [camera("cam1", K2, d2, R, T, 1920, 1280),
            camera("cam2", K1, d1, np.eye(3), np.zeros(3), 1920, 1280)]
    # Files im1..im42: column bits MSB..LSB then row bits, each pattern then inverse; im43 white,
    # im44 black (OpenCV GrayCodePattern order).
    frames = gray_frames("x", 11, 1, True) + gray_frames("y", 10, 1, True)
    frames += [{"kind": "constant", "level": 1.0, "role": "white"},
               {"kind": "constant", "level": 0.0, "role": "black"}]
    out_dir = os.path.join(ROOT, "data", "real", "statue")
    files = lambda c: [rel(out_dir, os.path.join(src, "statue_front_side", f"pattern_cam{c}_im{i}.jpg"))
                       for i in range(1, 45)]
    write("statue", {
        "format": "inspect3d-capture", "version": 1,
        "rig": {"units": "mm", "cameras": cams,
                "projector": {"name": "projector", "calibrated": False, "width": 1280, "height": 800}},
        "sequence": {"family": "gray_code", "projector_width": 1280, "projector_height": 800,
                     "axes": ["x", "y"], "stripe_px": 1, "complements": True, "references": True},
        "frames": frames,
        "cameras": [{"name": "cam1", "bit_depth": 8, "files": files(1)},
                    {"name": "cam2", "bit_depth": 8, "files": files(2)}],
        "info": {"source": "GSoC2015 statue dataset (OpenCV structured_light tutorial data)",
                 "notes": "camera files swapped relative to calibrationParameters.yml; see shared/data/README.md"}})


def slstudio_rig():
    fs = cv2.FileStorage(os.path.join(SHARED, "slstudio", "calibration", "calibration.xml"),
                         cv2.FILE_STORAGE_READ)
    Kc, kc = fs.getNode("Kc").mat(), fs.getNode("kc").mat()
    Kp, kp = fs.getNode("Kp").mat(), fs.getNode("kp").mat()
    Rp, Tp = fs.getNode("Rp").mat(), fs.getNode("Tp").mat()
    # Re-orthonormalize Rp: it is stored as float32 (orthonormal only to ~1e-7).
    u, _, vt = np.linalg.svd(Rp.astype(float))
    Rp = u @ vt
    cam = camera("cam0", Kc, kc, np.eye(3), np.zeros(3), 1688, 1352)
    proj = camera("projector", Kp, kp, Rp, Tp, 1824, 1140)
    del proj["sensor"]
    return {"units": "mm", "cameras": [cam], "projector": proj}


def slstudio(set_name, sequence, frames, count):
    src = os.path.join(SHARED, "slstudio", set_name)
    out_dir = os.path.join(ROOT, "data", "real", "slstudio-" + set_name)
    files = [rel(out_dir, os.path.join(src, f"frameSeq_{i:02d}.png")) for i in range(count)]
    seq = {"projector_width": 1824, "projector_height": 1140, "axes": ["x"]}
    seq.update(sequence)
    write("slstudio-" + set_name, {
        "format": "inspect3d-capture", "version": 1, "rig": slstudio_rig(), "sequence": seq,
        "frames": frames, "cameras": [{"name": "cam0", "bit_depth": 8, "files": files}],
        "info": {"source": "SLStudio example_data (jakobwilm/slstudio)"}})


def main():
    if not os.path.isdir(SHARED):
        sys.exit(f"no shared data at {SHARED}")
    statue()
    refs = [{"kind": "constant", "level": 1.0, "role": "white"},
            {"kind": "constant", "level": 0.0, "role": "black"}]
    # skull_gray: bits 10..1 of the 11-bit Gray code of the column; bit 0 is not projected.
    # Those bits equal the 10-bit Gray code of floor(x / 2): stripe_px 2, 10 bits.
    slstudio("skull_gray", {"family": "gray_code", "stripe_px": 2, "gray_bits": 10,
                            "complements": False, "references": True},
             refs + gray_frames("x", 10, 2, False), 12)
    slstudio("skull_2x3", {"family": "multi_frequency", "steps": 3, "periods_px": [114, 1824],
                           "unwrap": "hierarchical"},
             sinusoids("x", 114, 3) + sinusoids("x", 1824, 3), 6)
    slstudio("skull_3ps", {"family": "phase_shift", "steps": 3, "periods_px": [1824]},
             sinusoids("x", 1824, 3), 3)


if __name__ == "__main__":
    main()
