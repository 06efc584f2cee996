#!/usr/bin/python3
"""inspect3d's mesh deviation against Open3D 0.16 compute_distance, same inputs, same run.

    scripts/bench_deviation.py [--bin build/bench/deviation_bench] [--repeats 5] [--json]
                               [--cases end_cover_539k/surface_174k,...]

Runs bench/deviation_bench once to write its meshes and point sets (--deviation_write), then its
benchmarks (medians of --repeats repetitions: wall and process CPU), then
scripts/deviation_open3d_peer.py --bench on every case (medians of --repeats calls), and prints
the ratios Open3D / inspect3d. Set INSPECT3D_DATA for the bunny cases. --json prints one object.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PEER = os.path.join(HERE, "deviation_open3d_peer.py")


def run_ours(binary, work, repeats):
    out = subprocess.run(
        [binary, f"--deviation_write={work}", "--benchmark_format=json",
         f"--benchmark_repetitions={repeats}", "--benchmark_report_aggregates_only=true"],
        check=True, capture_output=True, text=True).stdout
    report = json.loads(out[out.index("{"):])
    medians = {}
    for b in report["benchmarks"]:
        if b.get("aggregate_name") != "median" or "error_occurred" in b:
            continue
        kind = b["run_name"].split("/")[0]
        medians[(kind, b.get("label", ""))] = {"ms": b["real_time"], "cpu_ms": b["cpu_time"]}
    return medians, report["context"]


def run_peer(work, case, repeats):
    out = subprocess.run(
        ["/usr/bin/python3", PEER, "--mesh", os.path.join(work, case["mesh_file"]),
         "--points", os.path.join(work, case["points_file"]), "--bench",
         "--repeats", str(repeats)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def ratio(a, b):
    return a / b if a and b else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "build", "bench", "deviation_bench"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default="", help="comma-separated labels (default: all)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="inspect3d_devbench_") as work:
        ours, context = run_ours(args.bin, work, args.repeats)
        with open(os.path.join(work, "manifest.json")) as f:
            manifest = json.load(f)
        wanted = set(filter(None, args.cases.split(",")))
        result = {"load_average_before": os.getloadavg(), "host": context.get("host_name"),
                  "cpus": context.get("num_cpus"), "repeats": args.repeats, "cases": {}}
        for case in manifest:
            label = case["label"]
            if wanted and label not in wanted:
                continue
            peer = run_peer(work, case, args.repeats)
            dev = ours.get(("BM_Deviation", label), {})
            cp = ours.get(("BM_ClosestPoints", label), {})
            zo = ours.get(("BM_ClosestPointsZOrder", label), {})
            o3d = peer["compute_distance"]
            result["open3d"] = peer["open3d"]
            result["cases"][label] = {
                "points": case["points"], "triangles": case["triangles"],
                "inspect3d_deviation": dev, "inspect3d_closest_points": cp,
                "inspect3d_closest_points_z_order": zo,
                "open3d_compute_distance": {"ms": o3d["ms"], "cpu_ms": o3d["cpu_ms"]},
                "open3d_build_ms": peer["build_ms"],
                "ratio_wall": ratio(o3d["ms"], dev.get("ms")),
                "ratio_cpu": ratio(o3d["cpu_ms"], dev.get("cpu_ms")),
                "ratio_wall_closest_points": ratio(o3d["ms"], cp.get("ms")),
                "ratio_wall_z_order": ratio(o3d["ms"], zo.get("ms"))}
        result["load_average_after"] = os.getloadavg()
    if args.json:
        print(json.dumps(result))
        return
    print(f"{'case':36} {'ours ms':>9} {'cpu':>7} {'o3d ms':>9} {'cpu':>7} {'ratio':>6}")
    for label, c in result["cases"].items():
        d, o = c["inspect3d_deviation"], c["open3d_compute_distance"]
        r = c["ratio_wall"]
        print(f"{label:36} {d.get('ms', float('nan')):9.1f} {d.get('cpu_ms', float('nan')):7.1f} "
              f"{o['ms']:9.1f} {o['cpu_ms']:7.1f} {r if r else float('nan'):6.2f}")


if __name__ == "__main__":
    sys.exit(main())
