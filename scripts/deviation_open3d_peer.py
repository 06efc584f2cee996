#!/usr/bin/python3
"""Open3D (Debian python3-open3d 0.16) point-to-mesh distances: the peer of inspect3d's deviation.

    scripts/deviation_open3d_peer.py --mesh M.ply --points P.npy --out D.npy
    scripts/deviation_open3d_peer.py --mesh M.ply --points P.npy --bench [--repeats N]

M.ply: the reference mesh (float vertices, as inspect3d writes it). P.npy: N x 3 float32 points
(the same floats inspect3d measures, so neither side rounds its input differently).

--out writes an N x 8 float64 array, one row per point:
  0 distance           RaycastingScene.compute_distance (unsigned, float32 inside Open3D)
  1 signed_distance    RaycastingScene.compute_signed_distance
  2 normal_sign        +1 / -1: side of the closest triangle's normal, sign((p - q) . n)
  3-5 closest point q  compute_closest_points "points"
  6-7 u, v             barycentric coordinates of q in its triangle ("primitive_uvs")
and prints one JSON line: version, counts and whether compute_signed_distance works here. In
Debian's 0.16 build it does not: its sign comes from count_intersections (ray casting, broken
like cast_rays), which returns 0, so the "signed" distance is the unsigned one everywhere. The
self-check below (the centre of a unit box must be occupied) detects that.

--bench times compute_distance (and compute_closest_points) on all points: one warm-up call that
also builds Open3D's BVH (reported as build), then the median of N calls, wall and process CPU
(all threads), printed as one JSON object.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import open3d as o3d


def make_scene(mesh_path):
    mesh = o3d.io.read_triangle_mesh(mesh_path)
    if len(mesh.triangles) == 0:
        sys.exit(f"{mesh_path}: no triangles")
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
    return scene, len(mesh.triangles)


def load_points(path):
    pts = np.load(path)
    if pts.ndim != 2 or pts.shape[1] != 3:
        sys.exit(f"{path}: need an N x 3 array, got shape {pts.shape}")
    return o3d.core.Tensor(np.ascontiguousarray(pts, dtype=np.float32))


def signed_distance_works():
    """compute_signed_distance is only usable when the inside of a closed box is inside."""
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(
        o3d.geometry.TriangleMesh.create_box()))
    q = o3d.core.Tensor(np.array([[0.5, 0.5, 0.5]], dtype=np.float32))
    return float(scene.compute_signed_distance(q).numpy()[0]) < 0.0


def answer(scene, points):
    dist = scene.compute_distance(points).numpy().astype(np.float64)
    signed = scene.compute_signed_distance(points).numpy().astype(np.float64)
    cp = scene.compute_closest_points(points)
    q = cp["points"].numpy().astype(np.float64)
    n = cp["primitive_normals"].numpy().astype(np.float64)
    uv = cp["primitive_uvs"].numpy().astype(np.float64)
    p = points.numpy().astype(np.float64)
    side = np.where(np.einsum("ij,ij->i", p - q, n) >= 0.0, 1.0, -1.0)
    return np.column_stack([dist, signed, side, q, uv])


def timed(fn, repeats):
    walls, cpus = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return {"ms": statistics.median(walls) * 1e3, "cpu_ms": statistics.median(cpus) * 1e3,
            "runs_ms": [w * 1e3 for w in walls]}


def bench(mesh_path, points, repeats):
    t0 = time.perf_counter()
    scene, triangles = make_scene(mesh_path)
    scene.compute_distance(points[:1])  # Open3D commits (builds) its Embree scene lazily
    build_ms = (time.perf_counter() - t0) * 1e3
    return {"open3d": o3d.__version__, "points": int(points.shape[0]), "triangles": triangles,
            "threads": os.cpu_count(), "build_ms": build_ms,
            "compute_distance": timed(lambda: scene.compute_distance(points), repeats),
            "compute_closest_points": timed(lambda: scene.compute_closest_points(points),
                                            repeats)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--points", required=True)
    ap.add_argument("--out")
    ap.add_argument("--bench", action="store_true")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    points = load_points(args.points)
    if args.bench:
        print(json.dumps(bench(args.mesh, points, args.repeats)))
        return
    if not args.out:
        sys.exit("need --out or --bench")
    scene, triangles = make_scene(args.mesh)
    np.save(args.out, answer(scene, points))
    print(json.dumps({"open3d": o3d.__version__, "points": int(points.shape[0]),
                      "triangles": triangles, "signed_distance_works": signed_distance_works()}))


if __name__ == "__main__":
    main()
