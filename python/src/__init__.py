"""tricam: fuses a time-of-flight camera with colour cameras into occlusion-aware coloured point clouds.

The C++ library's pipeline on NumPy arrays:

    import tricam
    rig = tricam.Rig.load(tricam.data_file("rigs/tricam.yaml"))
    fuser = tricam.Fuser(rig, method="visibility", mixed="uncolour")
    frame = fuser.fuse(xyz, [left_bgr, right_bgr])     # (H, W, 3) float32, one uint8 image per camera
    frame.rgb, frame.source, frame.occluded            # NumPy views of the result
    frame.to_pcd("000000_rgba.pcd")                    # the binary PCD tricam-grab writes

Classes: Rig, Fuser, FusedFrame, Grabber, Recording, FrameSet. Functions: detect_occlusion, eval_middlebury,
eval_scene, data_file, read_image, write_image. C++ errors raise tricam.Error (bad arguments ValueError,
missing files FileNotFoundError). See docs/python.md.
"""

import numpy as _np

from ._core import (  # noqa: F401  (the public API)
    Error,
    FrameSet,
    FusedFrame,
    Fuser,
    Grabber,
    Recording,
    Rig,
    __version__,
    data_file,
    detect_occlusion,
    eval_middlebury,
    eval_scene,
    read_image,
    write_image,
)

__all__ = [
    "Error", "FrameSet", "FusedFrame", "Fuser", "Grabber", "Recording", "Rig", "__version__", "data_file",
    "detect_occlusion", "eval_middlebury", "eval_scene", "read_image", "write_image",
]


def _to_open3d(self, coloured_only=False):
    """to_open3d(coloured_only=False) -> open3d.geometry.PointCloud

    The frame's points with depth (NaN points left out, so the cloud is not organized) and their colours
    (R G B in [0, 1]; points without colour are black). coloured_only keeps only the points that got a
    colour. Needs the optional open3d package: raises ImportError saying so when it is missing.
    """
    try:
        import open3d as o3d
    except ImportError as e:
        raise ImportError("FusedFrame.to_open3d needs the open3d package (pip install open3d); "
                          "to_pcd() writes PCD files without it") from e
    xyz = self.xyz.reshape(-1, 3)
    keep = _np.isfinite(xyz).all(axis=1)
    if self.mixed_policy == "drop":
        keep &= self.mixed.reshape(-1) == 0
    if coloured_only:
        keep &= self.source.reshape(-1) > 0
    cloud = o3d.geometry.PointCloud()
    cloud.points = o3d.utility.Vector3dVector(xyz[keep].astype(_np.float64))
    cloud.colors = o3d.utility.Vector3dVector(self.rgb.reshape(-1, 3)[keep].astype(_np.float64) / 255.0)
    return cloud


FusedFrame.to_open3d = _to_open3d

# The classes come from the extension module; present them as tricam.X in help() and repr().
for _name in ("FrameSet", "FusedFrame", "Fuser", "Grabber", "Recording", "Rig"):
    try:
        globals()[_name].__module__ = "tricam"
    except (AttributeError, TypeError):
        pass
del _name
