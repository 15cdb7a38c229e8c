#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, then configures, builds and runs the consumer against it.
set -euo pipefail
build=$1; src=$2; work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
"$work/build/consumer"
# The grabber through pcl::Grabber*: the virtual rig, and a recording made with the installed tricam-grab.
"$work/prefix/bin/tricam-grab" --frames 2 --no-pcd --record "$work/recording" > "$work/grab.log"
"$work/build/grab_consumer" "$work/recording"
"$work/build/libs_consumer"
