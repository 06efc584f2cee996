#!/usr/bin/python3
"""Open3D (Debian python3-open3d 0.16) point-to-plane ICP on the inputs of bench/icp_bench.

    build-<you>/bench/icp_bench --benchmark_filter=none --icp_write=DIR
    scripts/icp_open3d_peer.py DIR [--json] [--repeats N]

DIR holds model.ply (1 M points with normals), view.ply (300 k points) and truth.txt
(target_from_source). Two runs, each repeated N times (median reported):
  * "schedule": the same distance schedule as inspect3d's default (2, 0.5, 0.15 mm), each stage
    up to 30 iterations with Open3D's default relative criteria (1e-6);
  * "fixed30": 30 iterations at 0.5 mm with the relative criteria at 0, so exactly 30 run; its
    time / 30 is Open3D's time per iteration (this includes Open3D's kd-tree of the target, which
    registration_icp builds on every call).
Prints a summary, or one JSON object with --json.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import open3d as o3d

SCHEDULE_MM = (2.0, 0.5, 0.15)


def pose_error(truth, estimate):
    d = np.linalg.inv(truth) @ estimate
    cos = (np.trace(d[:3, :3]) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))), float(
        np.linalg.norm(d[:3, 3]) * 1e3)


def icp(source, target, init, distance, iterations, relative):
    criteria = o3d.pipelines.registration.ICPConvergenceCriteria(
        relative_fitness=relative, relative_rmse=relative, max_iteration=iterations)
    return o3d.pipelines.registration.registration_icp(
        source, target, distance, init,
        o3d.pipelines.registration.TransformationEstimationPointToPlane(), criteria)


def run_schedule(source, target):
    pose = np.eye(4)
    result = None
    for d in SCHEDULE_MM:
        result = icp(source, target, pose, d, 30, 1e-6)
        pose = result.transformation
    return result


def timed(fn, repeats):
    """Median wall and process-CPU seconds (all threads): the machine is shared, so CPU time is
    the figure that does not depend on what else runs."""
    walls, cpus, result = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--source-points", type=int, default=0,
                    help="use this many view points, chosen at random (seed 1); 0 = all")
    args = ap.parse_args()
    target = o3d.io.read_point_cloud(os.path.join(args.dir, "model.ply"))
    source = o3d.io.read_point_cloud(os.path.join(args.dir, "view.ply"))
    if 0 < args.source_points < len(source.points):
        pick = np.random.default_rng(1).choice(len(source.points), args.source_points,
                                               replace=False)
        source = source.select_by_index(sorted(pick.tolist()))
    truth = np.loadtxt(os.path.join(args.dir, "truth.txt"))
    if not target.has_normals():
        sys.exit("model.ply has no normals")
    out = {"open3d": o3d.__version__, "model_points": len(target.points),
           "view_points": len(source.points),
           "threads": os.cpu_count()}
    t_sched, c_sched, r_sched = timed(lambda: run_schedule(source, target), args.repeats)
    rot, trans = pose_error(truth, r_sched.transformation)
    out["schedule"] = {"distances_mm": SCHEDULE_MM, "ms_per_alignment": t_sched * 1e3,
                       "cpu_ms_per_alignment": c_sched * 1e3,
                       "fitness": r_sched.fitness, "rmse_mm": r_sched.inlier_rmse,
                       "rot_err_deg": rot, "trans_err_um": trans}
    t_fixed, c_fixed, r_fixed = timed(lambda: icp(source, target, np.eye(4), 0.5, 30, 0.0),
                                      args.repeats)
    rot, trans = pose_error(truth, r_fixed.transformation)
    out["fixed30"] = {"distance_mm": 0.5, "ms_per_alignment": t_fixed * 1e3,
                      "ms_per_iteration": t_fixed * 1e3 / 30,
                      "cpu_ms_per_iteration": c_fixed * 1e3 / 30, "fitness": r_fixed.fitness,
                      "rot_err_deg": rot, "trans_err_um": trans}
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")


if __name__ == "__main__":
    main()
