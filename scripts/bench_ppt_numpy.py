#!/usr/bin/python3
"""numpy peer of bench/thermo_bench: PPT (amplitude and phase at every bin) of 1000 frames of
640 x 512, measured in the same run as inspect3d's.

    scripts/bench_ppt_numpy.py [--bench build-<you>/bench/thermo_bench] [--repeats N] [--json]

The cube has the shape and formula of thermo_bench's synthetic_flash (float32, frames x rows x
cols). numpy (Debian 1.24, pocketfft, one thread) runs np.fft.rfft along the frames, then
amplitude = dt * |F| and phase = angle(F) as float32 into preallocated (501, 512, 640) arrays,
like inspect3d's PptResult. numpy's rfft works in complex128, so the cube is transformed in
slabs of 32 rows to bound memory (the whole cube at once needs ~6 GB; the FFT work is the same).
With --bench, the C++ benchmark runs first (its median per thread count is read from its JSON
output) and the ratio numpy / inspect3d is reported. Prints a summary, or one JSON object.
"""
import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

WIDTH, HEIGHT, FRAMES, RATE_HZ = 640, 512, 1000, 50.0
SLAB_ROWS = 32


def synthetic_flash():
    t = (np.arange(FRAMES, dtype=np.float64) + 1) / RATE_HZ
    sound = 1.0 / np.sqrt(t)
    flaw = sound * (1.0 + 0.3 * np.exp(-t / 2.0))
    cube = np.empty((FRAMES, HEIGHT, WIDTH), dtype=np.float32)
    cube[:] = (295.0 + sound)[:, None, None]
    cube[:, 216:296, 270:370] = (295.0 + flaw)[:, None, None]
    return cube


def ppt_numpy(cube, amplitude, phase):
    dt = 1.0 / RATE_HZ
    for r0 in range(0, HEIGHT, SLAB_ROWS):
        spectrum = np.fft.rfft(cube[:, r0:r0 + SLAB_ROWS, :], axis=0)
        amplitude[:, r0:r0 + SLAB_ROWS, :] = dt * np.abs(spectrum)
        phase[:, r0:r0 + SLAB_ROWS, :] = np.angle(spectrum)


def run_numpy(repeats):
    cube = synthetic_flash()
    bins = FRAMES // 2 + 1
    amplitude = np.empty((bins, HEIGHT, WIDTH), dtype=np.float32)
    phase = np.empty_like(amplitude)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        ppt_numpy(cube, amplitude, phase)
        times.append((time.perf_counter() - start) * 1e3)
    # Sanity: bin 1 phase differs between the flaw and the sound area, bin n is at n fs / N.
    contrast = float(phase[1, 256, 320] - phase[1, 10, 10])
    return {"median_ms": statistics.median(times), "runs_ms": times, "bins": bins,
            "bin1_phase_contrast_rad": contrast}


def run_bench(path):
    out = subprocess.run([path, "--benchmark_format=json"], check=True, capture_output=True,
                         text=True).stdout
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        if not b["name"].startswith("BM_PptAllBins/"):
            continue  # the fresh-output variant is reported by the benchmark itself
        threads = int(b["name"].split("threads:")[1].split("/")[0])
        runs.setdefault(threads, []).append(b["real_time"])
    return {str(k): {"median_ms": statistics.median(v), "runs_ms": v} for k, v in runs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", help="path of build-<you>/bench/thermo_bench")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    result = {"shape": [FRAMES, HEIGHT, WIDTH], "numpy": np.__version__}
    if a.bench:
        result["inspect3d"] = run_bench(a.bench)
    result["numpy_ppt"] = run_numpy(a.repeats)
    if a.bench:
        result["ratio_numpy_over_inspect3d"] = {
            k: result["numpy_ppt"]["median_ms"] / v["median_ms"]
            for k, v in result["inspect3d"].items()}
    if a.json:
        print(json.dumps(result))
        return 0
    print(f"PPT {FRAMES} x {HEIGHT} x {WIDTH}: numpy {result['numpy_ppt']['median_ms']:.0f} ms")
    for k, v in result.get("inspect3d", {}).items():
        ratio = result["ratio_numpy_over_inspect3d"][k]
        print(f"  inspect3d, {k} thread(s): {v['median_ms']:.0f} ms ({ratio:.2f}x numpy's speed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
