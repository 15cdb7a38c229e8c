"""The tricam Python module: every function, results against the C++ tools, error paths, threads."""
import json
import math
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import tricam
from conftest import SOURCE_DIR, tool


# ---- module --------------------------------------------------------------------------------------------------
def test_version_is_the_cmake_project_version():
    cmake = (SOURCE_DIR / "CMakeLists.txt").read_text()
    assert f"project(tricam VERSION {tricam.__version__} " in cmake


def test_docstrings_everywhere():
    for name in tricam.__all__:
        obj = getattr(tricam, name)
        if callable(obj) and name != "Error":
            assert obj.__doc__ and len(obj.__doc__) > 40, name
    for cls in (tricam.Fuser, tricam.FusedFrame, tricam.Rig, tricam.Grabber, tricam.Recording, tricam.FrameSet):
        for attr, value in vars(cls).items():
            if not attr.startswith("_"):
                assert getattr(value, "__doc__", None), f"{cls.__name__}.{attr}"
    assert "method" in tricam.Fuser.__doc__ and "fuse(" in tricam.Fuser.fuse.__doc__
    assert issubclass(tricam.Error, RuntimeError)


def test_data_file():
    assert pathlib.Path(tricam.data_file("rigs/tricam.yaml")).exists()
    with pytest.raises(tricam.Error):
        tricam.data_file("no/such/file.yaml")


def test_images_round_trip(tmp_path):
    img = np.random.default_rng(1).integers(0, 256, (7, 9, 3), dtype=np.uint8)
    tricam.write_image(str(tmp_path / "a.png"), img)
    assert np.array_equal(tricam.read_image(str(tmp_path / "a.png")), img)
    with pytest.raises(FileNotFoundError):
        tricam.read_image(str(tmp_path / "missing.png"))
    with pytest.raises(ValueError):
        tricam.write_image(str(tmp_path / "b.png"), img.astype(np.float32))
    with pytest.raises(tricam.Error):
        tricam.write_image(str(tmp_path / "no_dir" / "c.png"), img)


# ---- Rig -----------------------------------------------------------------------------------------------------
def test_rig_load_save_and_properties(rig, tmp_path):
    assert len(rig) == 2 and rig.camera_names == ["left", "right"]
    assert rig.tof["width"] == 176 and rig.tof["height"] == 144
    cam = rig.cameras[0]
    assert cam["R"].shape == (3, 3) and cam["t"].shape == (3,) and cam["distortion"].shape == (5,)
    assert rig.find_camera("right") == 1 and rig.find_camera("nope") == -1
    rig.save(str(tmp_path / "rig.yaml"))
    again = tricam.Rig.load(str(tmp_path / "rig.yaml"))
    assert again.camera_names == rig.camera_names
    np.testing.assert_allclose(again.cameras[1]["R"], rig.cameras[1]["R"], atol=1e-12)
    assert "176x144" in repr(rig)


def test_rig_from_dicts_matches_the_yaml_rig(rig):
    built = tricam.Rig(tof=rig.tof, cameras=rig.cameras)
    for a, b in zip(built.cameras, rig.cameras):
        for key in ("fx", "fy", "cx", "cy", "width", "height"):
            assert a[key] == b[key]
        np.testing.assert_array_equal(a["R"], b["R"])
        np.testing.assert_array_equal(a["t"], b["t"])
    # rvec + t, K, 4x4 T: the SDK calibrations' forms.
    c = rig.cameras[0]
    K = np.array([[c["fx"], 0, c["cx"]], [0, c["fy"], c["cy"]], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = c["R"]
    T[:3, 3] = c["t"]
    tof = {k: rig.tof[k] for k in ("width", "height", "fx", "fy", "cx", "cy", "distortion")}
    forms = [dict(width=c["width"], height=c["height"], K=K, distortion=list(c["distortion"]), rvec=c["rvec"], t=c["t"]),
             dict(width=c["width"], height=c["height"], K=K, distortion=c["distortion"], T=T)]
    for cam in forms:
        r = tricam.Rig(tof=tof, cameras=[cam])
        np.testing.assert_allclose(r.cameras[0]["R"], c["R"], atol=1e-9)
        assert r.cameras[0]["fx"] == c["fx"] and r.cameras[0]["name"] == "camera0"


def test_rig_errors(rig, tmp_path):
    tof = dict(width=176, height=144, fx=250, fy=250, cx=88, cy=72)
    cam = dict(name="c", width=640, height=480, fx=500, fy=500, cx=320, cy=240, R=np.eye(3), t=[0.05, 0, 0])
    tricam.Rig(tof=tof, cameras=[cam])
    with pytest.raises(ValueError, match="unknown key 'fxx'"):
        tricam.Rig(tof=dict(tof, fxx=1), cameras=[cam])
    with pytest.raises(ValueError, match="orthonormal|rotation|R"):
        tricam.Rig(tof=tof, cameras=[dict(cam, R=np.eye(3) * 2)])
    with pytest.raises(ValueError, match="t"):
        tricam.Rig(tof=tof, cameras=[{k: v for k, v in cam.items() if k != "t"}])
    with pytest.raises(ValueError, match="distortion"):
        tricam.Rig(tof=dict(tof, distortion=[0, 0, 0]), cameras=[cam])
    with pytest.raises(ValueError):
        tricam.Rig(tof=tof, cameras=[])
    with pytest.raises(FileNotFoundError):
        tricam.Rig.load(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("tof:\n  width: 176\n")
    with pytest.raises(tricam.Error, match="bad.yaml"):
        tricam.Rig.load(str(bad))


# ---- Fuser ---------------------------------------------------------------------------------------------------
def synthetic(rig, seed=0):
    """A wall at 1.5 m with a box in front, through the ToF's rays, and random colour images."""
    h, w = rig.tof["height"], rig.tof["width"]
    fuser = tricam.Fuser(rig)
    dist = np.full((h, w), 1.5, np.float32)
    dist[50:90, 60:100] = 0.9
    dist[0, :5] = 0  # no depth
    xyz = fuser.distance_to_xyz(dist)
    rng = np.random.default_rng(seed)
    images = [rng.integers(0, 256, (c["height"], c["width"], 3), dtype=np.uint8) for c in rig.cameras]
    return dist, np.ascontiguousarray(xyz), images


def test_fuse_outputs_and_views(rig):
    dist, xyz, images = synthetic(rig)
    frame = tricam.Fuser(rig).fuse(xyz, images)
    h, w = 144, 176
    assert frame.shape == (h, w) and frame.xyz.shape == (h, w, 3) and frame.xyz.dtype == np.float32
    assert frame.rgba.shape == (h, w) and frame.rgba.dtype == np.uint32
    assert frame.rgb.shape == (h, w, 3) and frame.rgb.dtype == np.uint8
    for name in ("source", "visible", "occluded", "mixed"):
        assert getattr(frame, name).shape == (h, w) and getattr(frame, name).dtype == np.uint8
    np.testing.assert_array_equal(frame.xyz, xyz)
    rgba = frame.rgba
    np.testing.assert_array_equal(frame.rgb[..., 0], (rgba >> 16) & 0xFF)
    np.testing.assert_array_equal(frame.rgb[..., 2], rgba & 0xFF)
    assert np.all((frame.source > 0) == ((rgba >> 24) == 255))
    assert frame.occluded.any() and (frame.source > 0).mean() > 0.5
    assert np.all(frame.source[0, :5] == 0)
    # Views share the frame's memory and keep it alive.
    s = frame.source
    assert not s.flags.owndata and s.base is not None
    del frame
    assert s.sum() > 0
    assert frame_amplitude_is_none(rig, xyz, images)


def frame_amplitude_is_none(rig, xyz, images):
    f = tricam.Fuser(rig).fuse(xyz, images)
    return f.amplitude is None and f.confidence is None


def test_distance_inputs_equal_xyz(rig):
    dist, xyz, images = synthetic(rig)
    fuser = tricam.Fuser(rig)
    a = fuser.fuse(xyz, images)
    b = fuser.fuse(dist, images)
    np.testing.assert_array_equal(a.rgba, b.rgba)
    np.testing.assert_array_equal(a.xyz, b.xyz)
    mm = np.round(dist * 1000).astype(np.uint16)
    c = fuser.fuse(mm, images, depth_scale=0.001)
    np.testing.assert_array_equal(
        c.xyz, fuser.fuse((mm.astype(np.float32) * np.float32(0.001)), images).xyz)
    # xyz given as any strided view is read the same.
    planar = np.ascontiguousarray(np.moveaxis(xyz, 2, 0))
    d = fuser.fuse(np.moveaxis(planar, 0, 2), images)
    np.testing.assert_array_equal(d.rgba, a.rgba)
    # out= reuses a frame's buffers.
    e = fuser.fuse(xyz, images, out=d)
    assert e is d


def test_options_and_validation(rig):
    f = tricam.Fuser(rig, method="paper", alpha=0.5, policy="most-direct", compensate=False, mixed="drop",
                     cameras=["right"], priority=[1, 0], visibility_tolerance_px=2.0, mixed_depth_rel=0.02)
    o = f.options
    assert (o["method"], o["alpha"], o["policy"], o["compensate"], o["mixed"]) == ("paper", 0.5, "most-direct", False, "drop")
    assert o["cameras"] == ["right"] and o["priority"] == ["right", "left"] and o["visibility_tolerance_px"] == 2.0
    f.set_options(method="improved")
    assert f.options["method"] == "improved" and f.options["mixed"] == "drop"
    with pytest.raises(ValueError, match="occlusion method|expected"):
        tricam.Fuser(rig, method="magic")
    with pytest.raises(ValueError, match="alpha"):
        tricam.Fuser(rig, method="paper", alpha=2.0)
    with pytest.raises(ValueError, match="policy"):
        tricam.Fuser(rig, policy="best")
    with pytest.raises(ValueError, match="keep|uncolour|drop"):
        tricam.Fuser(rig, mixed="erase")
    with pytest.raises(ValueError, match="no camera 'middle'"):
        tricam.Fuser(rig, cameras=["middle"])
    with pytest.raises(ValueError, match="priority"):
        tricam.Fuser(rig, priority=[5])
    with pytest.raises(ValueError):
        tricam.Fuser(rig, mixed_depth_abs=-1.0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'bogus'"):
        tricam.Fuser(rig, bogus=1)
    with pytest.raises(TypeError):
        tricam.Fuser(rig, margin="wide")


def test_policies_change_the_result(rig):
    dist, xyz, images = synthetic(rig)
    full = tricam.Fuser(rig).fuse(xyz, images)
    none = tricam.Fuser(rig, method="none").fuse(xyz, images)
    nocomp = tricam.Fuser(rig, compensate=False).fuse(xyz, images)
    assert none.occluded.sum() == 0 and full.occluded.sum() > 0
    assert (nocomp.source > 0).sum() < (full.source > 0).sum()


def test_fuse_errors(rig):
    dist, xyz, images = synthetic(rig)
    fuser = tricam.Fuser(rig)
    with pytest.raises(ValueError, match="float32"):
        fuser.fuse(xyz.astype(np.float64), images)
    with pytest.raises(ValueError, match=r"\(144, 176, 3\)"):
        fuser.fuse(xyz[:10], images)
    with pytest.raises(ValueError, match="depth_scale"):
        fuser.fuse(dist.astype(np.uint16), images)
    with pytest.raises(ValueError, match="distance image"):
        fuser.fuse(dist.astype(np.int32), images)
    with pytest.raises(ValueError, match="NumPy array"):
        fuser.fuse(xyz.tolist(), images)
    with pytest.raises(ValueError, match="1 colour images, the rig has 2"):
        fuser.fuse(xyz, images[:1])
    with pytest.raises(ValueError, match="list"):
        fuser.fuse(xyz, images[0])
    with pytest.raises(ValueError, match="uint8"):
        fuser.fuse(xyz, [images[0].astype(np.float32), images[1]])
    with pytest.raises(ValueError, match="expects 1024x768"):
        fuser.fuse(xyz, [images[0][:100], images[1]])
    with pytest.raises(ValueError, match="contiguous"):
        fuser.fuse(xyz, [images[0][:, ::-1], images[1]])
    with pytest.raises(ValueError, match="h, w"):
        fuser.fuse(xyz, [images[0][..., :2], images[1]])
    with pytest.raises(ValueError, match="amplitude must be uint16"):
        fuser.fuse(xyz, images, amplitude=dist)
    with pytest.raises(ValueError, match="confidence must be"):
        fuser.fuse(xyz, images, confidence=np.zeros((3, 3), np.uint16))
    # An absent camera (None) and grey / BGRA images are accepted.
    fuser.fuse(xyz, [None, images[1]])
    grey = np.ascontiguousarray(images[0][..., 0])
    bgra = np.concatenate([images[1], np.full(images[1].shape[:2] + (1,), 255, np.uint8)], axis=2)
    fuser.fuse(xyz, [grey, bgra])


def test_threads(rig):
    dist, xyz, images = synthetic(rig)
    reference = tricam.Fuser(rig).fuse(xyz, images).rgba.copy()
    shared = tricam.Fuser(rig)
    results, errors = [], []

    def work(fuser):
        try:
            for _ in range(20):
                results.append(np.array_equal(fuser.fuse(xyz, images).rgba, reference))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(shared if k % 2 else tricam.Fuser(rig),)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 80 and all(results)


# ---- detect_occlusion ----------------------------------------------------------------------------------------
def test_detect_occlusion_line():
    # The key runs forward, jumps back over 3 points (a nearer surface moved it forward), then forward again.
    u = np.array([0, 1, 2, 3, 4, 5, 6, 7, 8, 5.5, 6.5, 7.5, 9, 10, 11], np.float32) * 4
    depth = np.array([2] * 6 + [1] * 3 + [2] * 6, np.float32)
    for method in ("visibility", "improved", "paper"):
        st = tricam.detect_occlusion(u, depth, method=method, footprint=4.0)
        assert st.dtype == np.uint8 and st.shape == u.shape
        assert set(np.unique(st)) <= {2, 3} and (st == 3).any(), method
    st = tricam.detect_occlusion(u, depth, method="none")
    assert np.all(st == 2)
    u2, d2 = u.copy(), depth.copy()
    u2[0] = np.nan
    d2[1] = np.nan
    st = tricam.detect_occlusion(u2, d2)
    assert st[0] == 1 and st[1] == 0
    # Reverse scan of the mirrored line (key negated) gives the mirrored result.
    fwd = tricam.detect_occlusion(u, depth, footprint=4.0)
    rev = tricam.detect_occlusion(np.ascontiguousarray(-u[::-1]), np.ascontiguousarray(depth[::-1]), reverse=True,
                                  footprint=4.0)
    np.testing.assert_array_equal(fwd, rev[::-1])


def test_detect_occlusion_grid_and_errors():
    u = np.tile(np.array([0, 1, 2, 3, 4, 5, 6, 7, 8, 5.5, 6.5, 7.5, 9, 10, 11], np.float32) * 4, (3, 1))
    depth = np.tile(np.array([2] * 6 + [1] * 3 + [2] * 6, np.float32), (3, 1))
    st = tricam.detect_occlusion(u, depth, footprint=4.0)
    assert st.shape == (3, 15)
    np.testing.assert_array_equal(st[1], tricam.detect_occlusion(u[1].copy(), depth[1].copy(), footprint=4.0))
    start = np.full(u.shape, 2, np.uint8)
    start[:, 0] = 1
    assert np.all(tricam.detect_occlusion(u, depth, status=start, method="none")[:, 0] == 1)
    with pytest.raises(ValueError, match="float32"):
        tricam.detect_occlusion(u.astype(np.float64), depth)
    with pytest.raises(ValueError, match="same shape"):
        tricam.detect_occlusion(u, depth[:2])
    with pytest.raises(ValueError, match="contiguous"):
        tricam.detect_occlusion(u[:, ::2], depth[:, ::2])
    with pytest.raises(ValueError, match="zbuffer"):
        tricam.detect_occlusion(u, depth, method="zbuffer")
    with pytest.raises(ValueError, match="alpha"):
        tricam.detect_occlusion(u, depth, method="paper", alpha=3.0)
    with pytest.raises(TypeError):
        tricam.detect_occlusion(u, depth, nonsense=1)


# ---- against tricam-grab: PCDs byte for byte ------------------------------------------------------------------
def test_recording_fused_from_python_equals_tricam_grab_pcds(grabbed, tmp_path):
    rec = tricam.Recording(str(grabbed["rec"]))
    assert len(rec) >= 3 and rec.damage == ""
    fuser = tricam.Fuser(rec.rig)
    for k in range(3):
        fs = rec[k]
        assert fs.index == k and fs.xyz.shape == (144, 176, 3) and not fs.amplitude.flags.writeable
        assert len(fs.images) == 2 and fs.images[0].shape == (768, 1024, 3)
        frame = fuser.fuse(fs.xyz, fs.images, amplitude=fs.amplitude, confidence=fs.confidence)
        for kind in ("rgba", "fused"):
            ours = tmp_path / f"{k:06d}_{kind}.pcd"
            frame.to_pcd(str(ours), kind=kind)
            theirs = grabbed["out"] / f"{k:06d}_{kind}.pcd"
            assert ours.read_bytes() == theirs.read_bytes(), f"{kind} PCD of frame {k}"
    with pytest.raises(IndexError):
        rec[len(rec)]
    assert rec[-1].index == len(rec) - 1
    assert math.isfinite(rec.timestamp(0)) and "FrameSet" in repr(rec[0])


def test_grabber_playback_equals_tricam_grab_pcds(grabbed, tmp_path):
    frames = []
    for frame in tricam.Grabber("playback:" + str(grabbed["rec"]), frames=3):
        frames.append(frame)
        frame.to_pcd(str(tmp_path / f"{frame.index:06d}_rgba.pcd"))
        frame.to_pcd(str(tmp_path / f"{frame.index:06d}_fused.pcd"), kind="fused")
    assert [f.index for f in frames] == [0, 1, 2]
    for k in range(3):
        for kind in ("rgba", "fused"):
            assert (tmp_path / f"{k:06d}_{kind}.pcd").read_bytes() == (grabbed["out"] / f"{k:06d}_{kind}.pcd").read_bytes()


def test_pcd_errors(rig, tmp_path):
    dist, xyz, images = synthetic(rig)
    frame = tricam.Fuser(rig).fuse(xyz, images)
    with pytest.raises(ValueError, match="kind"):
        frame.to_pcd(str(tmp_path / "a.pcd"), kind="xyz")
    with pytest.raises(FileNotFoundError):
        frame.to_pcd(str(tmp_path / "missing" / "a.pcd"))


def test_to_open3d(rig):
    dist, xyz, images = synthetic(rig)
    frame = tricam.Fuser(rig).fuse(xyz, images)
    try:
        import open3d  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="open3d"):
            frame.to_open3d()
        return
    cloud = frame.to_open3d()
    assert len(cloud.points) == int(np.isfinite(xyz[..., 2]).sum())


# ---- Grabber -------------------------------------------------------------------------------------------------
def test_grabber_virtual_break_and_context_manager():
    g = tricam.Grabber("virtual:?realtime=0", method="visibility")
    assert g.rig.camera_names == ["left", "right"]
    n = 0
    for frame in g:
        assert frame.shape == (144, 176) and (frame.source > 0).any()
        n += 1
        if n == 2:
            break
    g.close()
    assert not g.running and list(g) == []
    with tricam.Grabber("virtual:?realtime=0&frames=5", frames=10) as g2:
        got = [f.index for f in g2]
    assert got == [0, 1, 2, 3, 4]
    assert g2.stats["fused"] >= 5 and g2.frames_delivered == 5


def test_grabber_stops_on_exception():
    with pytest.raises(RuntimeError, match="stop here"):
        with tricam.Grabber("virtual:?realtime=0") as g:
            for _ in g:
                raise RuntimeError("stop here")
    assert not g.running


def test_grabber_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        tricam.Grabber("playback:" + str(tmp_path / "none"))
    with pytest.raises(FileNotFoundError):
        tricam.Grabber("virtual:" + str(tmp_path / "none.yaml"))
    with pytest.raises(tricam.Error, match="unknown option"):
        tricam.Grabber("virtual:?nonsense=1")
    with pytest.raises(ValueError):
        tricam.Grabber("virtual:?realtime=0", method="magic")
    with pytest.raises(ValueError):
        tricam.Grabber("virtual:?realtime=0", frames=-1)


def test_recording_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        tricam.Recording(str(tmp_path / "none"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="rig.yaml"):
        tricam.Recording(str(tmp_path / "empty"))


# ---- evaluation against tricam-occlusion-eval --json ---------------------------------------------------------
def close(a, b, path=""):
    """The tool prints 10 significant digits."""
    if isinstance(b, dict):
        assert set(a) == set(b), path
        for k in b:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(b, list):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{k}]")
    elif isinstance(b, (int, float)) and not isinstance(b, bool):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), path
    else:
        assert a == b, path


def run_eval(*args):
    out = subprocess.run([tool("tricam-occlusion-eval"), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_eval_middlebury_equals_the_tool():
    d = str(SOURCE_DIR / "data" / "middlebury" / "tsukuba")
    close(tricam.eval_middlebury(d, 16), run_eval("--middlebury", d, "--scale", "16"))
    close(tricam.eval_middlebury(d, 16, method="improved", alpha=0.3, margin=0.5),
          run_eval("--middlebury", d, "--scale", "16", "--method", "improved", "--alpha", "0.3", "--margin", "0.5"))
    with pytest.raises(FileNotFoundError):
        tricam.eval_middlebury(d + "_missing", 16)
    with pytest.raises(ValueError):
        tricam.eval_middlebury(d, 16, method="magic")


def test_eval_scene_equals_the_tool():
    s = str(SOURCE_DIR / "data" / "scenes" / "paper_fig7.yaml")
    close(tricam.eval_scene(s, frames=1), run_eval("--scene", s, "--frames", "1"))
    with pytest.raises(FileNotFoundError):
        tricam.eval_scene(s + ".missing")


# ---- the example ---------------------------------------------------------------------------------------------
def test_example_fuse_recording(grabbed, tmp_path):
    import os
    import sys
    script = SOURCE_DIR / "python" / "examples" / "fuse_recording.py"
    subprocess.run([sys.executable, str(script), str(grabbed["rec"]), str(tmp_path)], check=True,
                   capture_output=True, env=dict(os.environ))
    pngs = sorted(tmp_path.glob("*_validity.png"))
    assert len(pngs) == len(tricam.Recording(str(grabbed["rec"])))
    img = tricam.read_image(str(pngs[0]))
    assert img.shape == (144 * 4, 176 * 4, 3) and img.any()


def test_to_open3d_with_a_stand_in_module(rig, monkeypatch):
    """The open3d branch, with a minimal stand-in for open3d's PointCloud and Vector3dVector."""
    import sys
    import types

    class PointCloud:
        points = colors = None

    fake = types.ModuleType("open3d")
    fake.geometry = types.SimpleNamespace(PointCloud=PointCloud)
    fake.utility = types.SimpleNamespace(Vector3dVector=lambda a: np.asarray(a))
    monkeypatch.setitem(sys.modules, "open3d", fake)
    dist, xyz, images = synthetic(rig)
    frame = tricam.Fuser(rig).fuse(xyz, images)
    cloud = frame.to_open3d()
    valid = np.isfinite(xyz).all(axis=2)
    assert cloud.points.shape == (valid.sum(), 3) and cloud.points.dtype == np.float64
    np.testing.assert_array_equal(cloud.colors * 255, frame.rgb[valid].astype(np.float64))
    assert len(frame.to_open3d(coloured_only=True).points) == int((valid & (frame.source > 0)).sum())


def test_mixed_drop_gives_nan_points_in_the_pcd(grabbed, tmp_path):
    rec = tricam.Recording(str(grabbed["rec"]))
    fs = rec[0]
    frame = tricam.Fuser(rec.rig, mixed="drop").fuse(fs.xyz, fs.images, amplitude=fs.amplitude)
    assert frame.mixed_policy == "drop" and frame.mixed.any()
    path = tmp_path / "drop.pcd"
    frame.to_pcd(str(path))
    data = path.read_bytes()
    body = np.frombuffer(data[data.index(b"DATA binary\n") + 12:], dtype=np.float32).reshape(-1, 4)
    assert np.isnan(body[frame.mixed.reshape(-1) == 1, 0]).all()
