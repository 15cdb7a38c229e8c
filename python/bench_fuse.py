#!/usr/bin/env python3
"""Times tricam.Fuser.fuse on a 176x144 frame from Python, next to tricam-bench's BM_Fuse/176x144.

The scene is BM_Fuse's (tools/bench/tricam_bench.cpp): a 176x144 ToF camera looking at a back wall at 2.5 m,
a strip at 1.2 m and a sphere, 0.5 % dropouts, and two 1024x768 colour cameras 6 cm either side, toed in by
1 degree, with random images. It prints the median of --calls fuse() calls (after a warm-up) and, with
--bench PATH, runs `PATH --benchmark_filter=BM_Fuse/176` right after and prints both times and their ratio.

    PYTHONPATH=build/python python3 python/bench_fuse.py --bench build/bin/tricam-bench
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import time

import numpy as np

import tricam


def toe_in(centre_x, toe_deg):
    """ToF -> camera pose of a camera at (centre_x, 0, 0) turned towards the rig's axis (as BM_Fuse's toeIn)."""
    th = math.radians(toe_deg) * (1.0 if centre_x < 0 else -1.0)
    c, s = math.cos(th), math.sin(th)
    R = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    return R, -R @ np.array([centre_x, 0.0, 0.0])


def bench_scene(w=176, h=144, cw=1024, ch=768, cf=1100.0, seed=0x7121CA3):
    f = 250.0 * w / 176.0
    tof = dict(width=w, height=h, fx=f, fy=f, cx=(w - 1) / 2, cy=(h - 1) / 2)
    cameras = []
    for k, name in enumerate(("left", "right")):
        R, t = toe_in(-0.06 if k == 0 else 0.06, 1.0)
        cameras.append(dict(name=name, width=cw, height=ch, fx=cf, fy=cf, cx=(cw - 1) / 2, cy=(ch - 1) / 2,
                            distortion=[-0.2, 0.1, 0.001, -0.001, 0.0], R=R, t=t))
    rig = tricam.Rig(tof=tof, cameras=cameras)
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    dx, dy = (cols - tof["cx"]) / f, (rows - tof["cy"]) / f
    t = np.full((h, w), 2.5)
    sx, sy = dx * 1.2, dy * 1.2
    t[(sx >= -0.32) & (sx <= -0.12) & (sy >= -0.25) & (sy <= 0.3)] = 1.2
    sc, sr = np.array([0.15, 0.02, 0.9]), 0.12
    a = dx * dx + dy * dy + 1.0
    b = -2.0 * (dx * sc[0] + dy * sc[1] + sc[2])
    cc = sc @ sc - sr * sr
    disc = b * b - 4 * a * cc
    with np.errstate(invalid="ignore"):
        ts = (-b - np.sqrt(disc)) / (2 * a)
    hit = (disc >= 0) & (ts > 0) & (ts < t)
    t[hit] = ts[hit]
    xyz = np.stack([dx * t, dy * t, t], axis=2).astype(np.float32)
    rng = np.random.default_rng(seed)
    xyz[rng.random((h, w)) < 0.005] = np.nan
    images = [rng.integers(0, 256, (ch, cw, 3), dtype=np.uint8) for _ in range(2)]
    return rig, xyz, images


def time_python(calls, reuse):
    rig, xyz, images = bench_scene()
    fuser = tricam.Fuser(rig)
    frame = fuser.fuse(xyz, images)
    for _ in range(20):  # warm-up: caches, allocator
        fuser.fuse(xyz, images, out=frame if reuse else None)
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        fuser.fuse(xyz, images, out=frame if reuse else None)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6, (frame.source > 0).sum()


def time_cpp(bench, name):
    """Median real time (us) of one tricam-bench benchmark over 5 repetitions."""
    out = subprocess.run([bench, f"--benchmark_filter=^{name}$", "--benchmark_format=json",
                          "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
                         check=True, capture_output=True, text=True)
    for b in json.loads(out.stdout)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
            return b["real_time"] * scale
    raise RuntimeError(f"no median of {name} in tricam-bench's output")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=500, help="fuse() calls timed (at least 200)")
    p.add_argument("--bench", help="tricam-bench to run right after, for BM_Fuse/176x144")
    args = p.parse_args()
    if args.calls < 200:
        p.error("--calls must be at least 200")
    new_us, coloured = time_python(args.calls, reuse=False)
    reuse_us, _ = time_python(args.calls, reuse=True)
    print(f"python fuse(), 176x144, 2 cameras: median {new_us:.1f} us per call ({args.calls} calls, "
          f"a new FusedFrame each), {reuse_us:.1f} us with out= reusing one; {coloured} points coloured")
    if args.bench:
        # BM_Fuse also fills a PCL cloud (toPointCloud), which fuse() does not; BM_StageCloud times that part.
        cpp_us = time_cpp(args.bench, "BM_Fuse/176x144")
        cloud_us = time_cpp(args.bench, "BM_StageCloud/176x144")
        print(f"tricam-bench BM_Fuse/176x144 (Fuser::fuse + toPointCloud): median {cpp_us:.1f} us; "
              f"BM_StageCloud/176x144 (toPointCloud): {cloud_us:.1f} us; fuse alone {cpp_us - cloud_us:.1f} us")
        print(f"ratio python / BM_Fuse: {new_us / cpp_us:.2f} (new frame), {reuse_us / cpp_us:.2f} (out=); "
              f"python / (BM_Fuse - BM_StageCloud): {new_us / (cpp_us - cloud_us):.2f}, "
              f"{reuse_us / (cpp_us - cloud_us):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
