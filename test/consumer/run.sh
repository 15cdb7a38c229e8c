#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, then configures, builds and runs the consumer against it.
set -euo pipefail
build=$1; src=$2; work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
# The consumer is compiled like the tree it links (the same compiler and flags: a sanitizer build's libraries
# need the sanitizer's runtime).
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_C_COMPILER="$(cache CMAKE_C_COMPILER)" -DCMAKE_CXX_COMPILER="$(cache CMAKE_CXX_COMPILER)" \
      -DCMAKE_CXX_FLAGS="$(cache CMAKE_CXX_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(cache CMAKE_EXE_LINKER_FLAGS)" \
      > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
"$work/build/consumer"
# The grabber through pcl::Grabber*: the virtual rig, and a recording made with the installed tricam-grab.
"$work/prefix/bin/tricam-grab" --frames 2 --no-pcd --record "$work/recording" > "$work/grab.log"
"$work/build/grab_consumer" "$work/recording"
"$work/build/libs_consumer"
