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
# The test mode's sanitizer and fuzzing stage builds with clang (libFuzzer is clang's).
[ "$mode" = test ] && pkgs+=(clang libclang-rt-14-dev)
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
    # Each stage prints its time at the end ("stage times:").
    times=()
    stage() { times+=("$1 $(( $(date +%s) - t_stage )) s"); t_stage=$(date +%s); }
    t_stage=$(date +%s)
    cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DTRICAM_BUILD_TESTS=ON -DTRICAM_BUILD_BENCHMARKS=ON "${py[@]}"
    cmake --build "$build" -j"$jobs"
    stage "build"
    (cd "$build" && ctest --output-on-failure -j"$jobs")
    stage "CTest"
    # ---- Sanitizers and fuzzing (TRICAM_SKIP_SANITIZERS=1 skips this stage).
    # One clang build with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer's coverage
    # instrumentation) runs the whole CTest suite, then each fuzz target on a copy of its corpus for
    # TRICAM_FUZZ_RUNS inputs (default 20000, fixed seed) or TRICAM_FUZZ_SECONDS (default 60), whichever ends first; a crash, leak, input over 1 s or over 1 GB fails. Findings are written to
    # $asan/fuzz-work/findings/<target>/; copy each into test/fuzz/regressions/<target>/, which plain CTest replays.
    # (The Python module is left out: the interpreter is not instrumented; the suites test the same code.)
    if [ "${TRICAM_SKIP_SANITIZERS:-0}" != "1" ]; then
      asan="$build-asan"
      san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -fsanitize=fuzzer-no-link"
      # -O1 -g1: the usual sanitizer settings (line tables for the reports), and quicker to build than -O2 -g.
      CC=clang CXX=clang++ cmake -S "$here" -B "$asan" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" \
            -DCMAKE_C_FLAGS_RELEASE="-O1 -g1" -DTRICAM_BUILD_BENCHMARKS=OFF \
            -DTRICAM_BUILD_PYTHON=OFF -DTRICAM_BUILD_FUZZERS=ON -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" \
            -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$asan.configure.log"
      cmake --build "$asan" -j"$jobs" > "$asan.build.log" || { tail -50 "$asan.build.log"; exit 1; }
      stage "sanitizer build"
      # Third-party findings left out: PCL 1.13's OUR-CVFH frees with delete what it allocated with malloc
      # (alloc_dealloc_mismatch), and OpenCV's gphoto2 camera backend leaks its USB scan (not loaded).
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:alloc_dealloc_mismatch=0"
      export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
      export LSAN_OPTIONS="suppressions=$here/test/sanitizers/lsan.supp:print_suppressions=0"
      export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$here/test/sanitizers/ubsan.supp"
      (cd "$asan" && ctest --output-on-failure -j"$jobs")
      stage "sanitizer CTest"
      # A fixed seed and input count (the same inputs each run), capped at TRICAM_FUZZ_SECONDS per target.
      TRICAM_FUZZ_RUNS=${TRICAM_FUZZ_RUNS:-20000} bash "$here/test/fuzz/run_all.sh" "$asan/bin" "$asan/fuzz-work" \
        "${TRICAM_FUZZ_SECONDS:-60}" "$jobs"
      stage "fuzzing"
      unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS OPENCV_VIDEOIO_PRIORITY_GPHOTO2
    fi
    # ---- Threads under ThreadSanitizer (TRICAM_SKIP_TSAN=1 skips): the grabber's start/stop, stop-from-
    # callback, fault, trigger and playback tests; the recognition runner's worker pool; the virtual rig's
    # threaded renderer.
    if [ "${TRICAM_SKIP_TSAN:-0}" != "1" ]; then
      tsan="$build-tsan"
      cmake -S "$here" -B "$tsan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRICAM_BUILD_BENCHMARKS=OFF -DTRICAM_BUILD_PYTHON=OFF \
            -DCMAKE_C_FLAGS=-fsanitize=thread -DCMAKE_CXX_FLAGS=-fsanitize=thread -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
            > "$tsan.configure.log"
      cmake --build "$tsan" -j"$jobs" --target tricam-test-grabber tricam-test-recognition tricam-test-sim
      export TSAN_OPTIONS="halt_on_error=1 suppressions=$here/test/grabber/tsan.supp"
      "$tsan/bin/tricam-test-grabber" \
        --gtest_filter='GrabberThreads.*:GrabberFaults.*:GrabberOptions.*:GrabberPlayback.*:Synchronizer.*:Sr4000Device.*:OpenCvCamera.*'
      "$tsan/bin/tricam-test-recognition" --gtest_filter="${TRICAM_TSAN_RECOGNITION:-Experiment.ConditionsShareThePosesAndSplitByBarColour}"
      "$tsan/bin/tricam-test-sim" --gtest_filter="${TRICAM_TSAN_SIM:-VirtualRigDeterminism.*}"
      unset TSAN_OPTIONS
      stage "ThreadSanitizer"
    fi
    echo "stage times: $(IFS=,; echo "${times[*]}")"
    ;;
  *)
    echo "usage: bash tools/setup.sh main|test [build-dir]" >&2
    exit 2
    ;;
esac
