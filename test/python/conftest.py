"""Shared fixtures: paths handed over by CTest, and one recording made by tricam-grab with its PCDs."""
import os
import pathlib
import subprocess

import pytest

import tricam

SOURCE_DIR = pathlib.Path(os.environ.get("TRICAM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BIN_DIR = pathlib.Path(os.environ.get("TRICAM_BIN_DIR", SOURCE_DIR / "build" / "bin"))


def tool(name):
    path = BIN_DIR / name
    if not path.exists():
        pytest.skip(f"{path} is not built")
    return str(path)


@pytest.fixture(scope="module")
def rig():
    return tricam.Rig.load(str(SOURCE_DIR / "data" / "rigs" / "tricam.yaml"))


@pytest.fixture(scope="module")
def grabbed(tmp_path_factory):
    """tricam-grab on the virtual rig's demo scene: 3 frame sets, their PCDs and the recording of the raw sets."""
    base = tmp_path_factory.mktemp("grab")
    out, rec = base / "pcd", base / "rec"
    subprocess.run([tool("tricam-grab"), "--device", "virtual:?realtime=0", "--frames", "3", "--out", str(out),
                    "--record", str(rec)], check=True, capture_output=True)
    return {"out": out, "rec": rec}
