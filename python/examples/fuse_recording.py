#!/usr/bin/env python3
"""Fuses every frame set of a recording and writes a PNG of each frame's validity mask.

    PYTHONPATH=build/python python3 python/examples/fuse_recording.py REC_DIR OUT_DIR [--method visibility]

REC_DIR is a recording (tricam-grab --record REC_DIR). For frame k it writes OUT_DIR/NNNNNN_validity.png at
4x the ToF's size: green = coloured by the first camera, blue = coloured by another camera (compensated
or second choice), red = no camera sees the point, black = no depth, yellow = a mixed (flying) pixel. The
PNG is written with tricam.write_image (OpenCV), or with matplotlib when --matplotlib is given.
"""
import argparse
import pathlib
import sys

import numpy as np

import tricam

# BGR, as OpenCV writes it.
COLOURS = {
    "first": (60, 180, 60),
    "other": (200, 120, 30),
    "none": (40, 40, 220),
    "no_depth": (0, 0, 0),
    "mixed": (0, 220, 220),
}


def validity_image(frame, scale=4):
    """The frame's validity classes as a BGR uint8 image, each ToF pixel a scale x scale block."""
    img = np.zeros(frame.shape + (3,), np.uint8)
    has_depth = np.isfinite(frame.xyz[..., 2])
    img[has_depth & (frame.source == 1)] = COLOURS["first"]
    img[has_depth & (frame.source > 1)] = COLOURS["other"]
    img[has_depth & (frame.source == 0)] = COLOURS["none"]
    img[has_depth & (frame.mixed == 1)] = COLOURS["mixed"]
    return np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)


def write_png(path, bgr, use_matplotlib):
    if use_matplotlib:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        plt.imsave(path, bgr[..., ::-1])
    else:
        tricam.write_image(path, bgr)


def main():
    p = argparse.ArgumentParser(description="Fuse a recording and write validity-mask PNGs.")
    p.add_argument("recording")
    p.add_argument("out")
    p.add_argument("--method", default="visibility", help="occlusion detector (default visibility)")
    p.add_argument("--mixed", default="uncolour", help="keep | uncolour | drop")
    p.add_argument("--matplotlib", action="store_true", help="write the PNGs with matplotlib")
    args = p.parse_args()

    rec = tricam.Recording(args.recording)
    fuser = tricam.Fuser(rec.rig, method=args.method, mixed=args.mixed)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for k in range(len(rec)):
        fs = rec[k]
        frame = fuser.fuse(fs.xyz, fs.images, amplitude=fs.amplitude, confidence=fs.confidence)
        path = out / f"{fs.index:06d}_validity.png"
        write_png(str(path), validity_image(frame), args.matplotlib)
        with_depth = np.isfinite(frame.xyz[..., 2]).sum()
        coloured = (frame.source > 0).sum()
        print(f"frame {fs.index}: {with_depth} points, {coloured / max(with_depth, 1):.4f} coloured, "
              f"{(frame.source > 1).sum()} by a second camera -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
