#!/usr/bin/python3
"""Open3D 0.16 (Debian python3-open3d) on the inputs of `inspect3d experiment registration`.

    inspect3d experiment registration --work-dir DIR --json > ours.json
    scripts/registration_open3d_peer.py DIR [--json] [--max-trials-per-part N]
        [--trials-out FILE] [--seed S]

DIR holds trials.json (source/target view files, the random perturbation applied to the source
and the true target_from_source) and one folder of PLY views per part. Open3D's textbook global
registration is run on exactly the same pairs: voxel down-sampling (voxel = source bounding-box
diagonal / 70, as inspect3d's automatic FPFH voxel), normals (radius 2 voxels), FPFH (radius 5
voxels, 100 neighbours), RANSAC on feature matches with the edge-length (0.9) and distance
(1.5 voxels) checkers (100 000 iterations, confidence 0.999), then point-to-plane ICP with
inspect3d's schedule (2, 0.5, 0.15 mm, 30 iterations each) on the full clouds. Success as in the
experiment: rotation error < 0.05 deg and displacement error at the source centroid < 0.02 mm.
--trials-out appends one JSON line per trial as it finishes (index, part, errors, times), so a
long run that is stopped still leaves its figures; --seed seeds Open3D's RANSAC (default 1).
"""
import argparse
import json
import os
import statistics
import time

import numpy as np
import open3d as o3d

REG = o3d.pipelines.registration


def pose_error(estimate, truth, at):
    d = estimate[:3, :3] @ truth[:3, :3].T
    cos = (np.trace(d) - 1.0) / 2.0
    rot = float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    p = np.append(at, 1.0)
    return rot, float(np.linalg.norm((estimate @ p - truth @ p)[:3]) * 1e3)


def load(path, perturbation=None):
    cloud = o3d.io.read_point_cloud(path)
    if perturbation is not None:
        cloud.transform(perturbation)
    return cloud


def features(cloud, voxel):
    down = cloud.voxel_down_sample(voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    fpfh = REG.compute_fpfh_feature(
        down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    return down, fpfh


def register(source, target):
    extent = source.get_max_bound() - source.get_min_bound()
    voxel = float(np.linalg.norm(extent)) / 70.0
    t0 = time.perf_counter()
    sd, sf = features(source, voxel)
    td, tf = features(target, voxel)
    checkers = [REG.CorrespondenceCheckerBasedOnEdgeLength(0.9),
                REG.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)]
    coarse = REG.registration_ransac_based_on_feature_matching(
        sd, td, sf, tf, True, 1.5 * voxel, REG.TransformationEstimationPointToPoint(False), 3,
        checkers, REG.RANSACConvergenceCriteria(100000, 0.999))
    t1 = time.perf_counter()
    target.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(16))
    T = coarse.transformation
    for distance in (2.0, 0.5, 0.15):
        T = REG.registration_icp(source, target, distance, T,
                                 REG.TransformationEstimationPointToPlane(),
                                 REG.ICPConvergenceCriteria(max_iteration=30)).transformation
    t2 = time.perf_counter()
    return T, (t1 - t0) * 1e3, (t2 - t1) * 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--max-trials-per-part", type=int, default=0, help="0 = all")
    ap.add_argument("--trials-out", help="append one JSON line per trial to this file")
    ap.add_argument("--seed", type=int, default=1, help="Open3D's random seed (RANSAC)")
    a = ap.parse_args()
    trials = json.load(open(os.path.join(a.dir, "trials.json")))
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    o3d.utility.random.seed(a.seed)
    log = open(a.trials_out, "a") if a.trials_out else None
    per_part = {}
    for index, t in enumerate(trials):
        part = per_part.setdefault(t["part"], {"trials": 0, "success": 0, "rot": [], "trans": [],
                                              "coarse_ms": [], "fine_ms": []})
        if a.max_trials_per_part and part["trials"] >= a.max_trials_per_part:
            continue
        folder = os.path.join(a.dir, t["part"])
        source = load(os.path.join(folder, t["source"]), np.array(t["perturbation"]))
        target = load(os.path.join(folder, t["target"]))
        T, coarse_ms, fine_ms = register(source, target)
        rot, trans = pose_error(T, np.array(t["truth_target_from_source"]),
                                np.asarray(source.points).mean(axis=0))
        part["trials"] += 1
        part["success"] += rot < 0.05 and trans < 20.0
        part["rot"].append(rot)
        part["trans"].append(trans)
        part["coarse_ms"].append(coarse_ms)
        part["fine_ms"].append(fine_ms)
        if log:
            log.write(json.dumps({"index": index, "part": t["part"], "rotation_error_deg": rot,
                                  "translation_error_um": trans, "coarse_ms": coarse_ms,
                                  "fine_ms": fine_ms}) + "\n")
            log.flush()
    out = {"peer": "open3d " + o3d.__version__, "parts": {}}
    for name, p in per_part.items():
        out["parts"][name] = {
            "trials": p["trials"],
            "success_rate": p["success"] / max(1, p["trials"]),
            "median_rotation_error_deg": statistics.median(p["rot"]) if p["rot"] else 0.0,
            "median_translation_error_um": statistics.median(p["trans"]) if p["trans"] else 0.0,
            "median_coarse_ms": statistics.median(p["coarse_ms"]) if p["coarse_ms"] else 0.0,
            "median_fine_ms": statistics.median(p["fine_ms"]) if p["fine_ms"] else 0.0}
    if a.json:
        print(json.dumps(out))
    else:
        print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
