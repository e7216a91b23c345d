#!/usr/bin/env bash
# Builds the Fast DDS peers of the ROS 2 tests into OUT_DIR: fastdds_operator (operator.cpp)
# and fastdds_rig (rig.cpp). fastddsgen generates the type support from ros2_types.idl; g++
# compiles against Debian's Fast DDS 2.9 (packages libfastrtps-dev, fastddsgen; tools/test.sh
# installs them). Reuses binaries newer than every source here.
# Usage: build.sh OUT_DIR; prints OUT_DIR.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$1"
mkdir -p "$out/gen"
fresh=true
for bin in fastdds_operator fastdds_rig; do
    for src in "$here"/*; do
        if [ ! -x "$out/$bin" ] || [ "$src" -nt "$out/$bin" ]; then
            fresh=false
        fi
    done
done
if ! $fresh; then
    fastddsgen -replace -d "$out/gen" "$here/ros2_types.idl" >&2
    g++ -std=c++14 -O1 -c -I "$out/gen" -o "$out/gen/types.o" "$out/gen/ros2_types.cxx"
    g++ -std=c++14 -O1 -c -I "$out/gen" -o "$out/gen/pubsub.o" "$out/gen/ros2_typesPubSubTypes.cxx"
    for bin in fastdds_operator fastdds_rig; do
        src="$here/${bin#fastdds_}.cpp"
        g++ -std=c++14 -O1 -I "$out/gen" -I "$here" -o "$out/$bin.tmp" "$src" \
            "$out/gen/types.o" "$out/gen/pubsub.o" -lfastrtps -lfastcdr -lpthread >&2
        mv "$out/$bin.tmp" "$out/$bin"
    done
fi
echo "$out"
