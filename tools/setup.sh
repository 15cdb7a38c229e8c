#!/usr/bin/env bash
# tricam set-up on a fresh Debian 12 machine: installs what is missing, builds, and runs either the main job
# (`main`) or every test (`test`). Usage: bash tools/setup.sh main|test [build-dir]
set -euo pipefail
mode=${1:-main}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$here/build}

pkgs=(libpcl-dev libopencv-dev libopencv-contrib-dev libvtk9-dev libusb-1.0-0-dev libboost-all-dev libeigen3-dev
      libgtest-dev libbenchmark-dev xvfb xauth cmake g++ make pkg-config pcl-tools
      pybind11-dev python3-dev python3-numpy python3-pytest)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
# The Python module builds against Debian's interpreter, whose pybind11 and NumPy the list above installs
# (another python3 earlier on PATH, e.g. pyenv's, lacks them).
py=()
[ -x /usr/bin/python3 ] && py=(-DPython3_EXECUTABLE=/usr/bin/python3)
case "$mode" in
  main)
    cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DTRICAM_BUILD_TESTS=OFF -DTRICAM_BUILD_BENCHMARKS=OFF "${py[@]}"
    cmake --build "$build" -j"$jobs"
    # The main job: the grabber on the virtual rig's demo scene (the paper's Fig. 7) — 10 fused frame sets,
    # binary PCDs (PointXYZRGBA and tricam::PointFused) in ./tricam_out, per-frame occlusion statistics.
    "$build/bin/tricam-grab" --frames 10 --out "${TRICAM_OUT:-tricam_out}"
    ;;
  test)
    cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DTRICAM_BUILD_TESTS=ON -DTRICAM_BUILD_BENCHMARKS=ON "${py[@]}"
    cmake --build "$build" -j"$jobs"
    (cd "$build" && ctest --output-on-failure -j"$jobs")
    # The grabber's threading under ThreadSanitizer: a second build of its test binary with -fsanitize=thread,
    # running the start/stop, stop-from-callback, fault, trigger and playback tests (TRICAM_SKIP_TSAN=1 skips).
    if [ "${TRICAM_SKIP_TSAN:-0}" != "1" ]; then
      tsan="$build-tsan"
      cmake -S "$here" -B "$tsan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRICAM_BUILD_BENCHMARKS=OFF \
            -DCMAKE_C_FLAGS=-fsanitize=thread -DCMAKE_CXX_FLAGS=-fsanitize=thread -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread
      cmake --build "$tsan" -j"$jobs" --target tricam-test-grabber
      TSAN_OPTIONS="halt_on_error=1 suppressions=$here/test/grabber/tsan.supp" "$tsan/bin/tricam-test-grabber" \
        --gtest_filter='GrabberThreads.*:GrabberFaults.*:GrabberOptions.*:GrabberPlayback.*:Synchronizer.*:Sr4000Device.*:OpenCvCamera.*'
    fi
    ;;
  *)
    echo "usage: bash tools/setup.sh main|test [build-dir]" >&2
    exit 2
    ;;
esac
