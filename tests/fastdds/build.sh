#!/usr/bin/env bash
# Builds the Fast DDS operator peer (tests/fastdds/operator.cpp) into OUT_DIR: fastddsgen
# generates the type support from ros2_types.idl, g++ compiles it against Debian's Fast DDS 2.9
# (packages libfastrtps-dev, fastddsgen; tools/test.sh installs them). Reuses a binary newer
# than its sources. Usage: build.sh OUT_DIR; prints the binary's path.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$1"
bin="$out/fastdds_operator"
mkdir -p "$out/gen"
if [ -x "$bin" ] && [ "$bin" -nt "$here/operator.cpp" ] && [ "$bin" -nt "$here/ros2_types.idl" ] \
    && [ "$bin" -nt "$here/build.sh" ]; then
    echo "$bin"
    exit 0
fi
fastddsgen -replace -d "$out/gen" "$here/ros2_types.idl" >&2
g++ -std=c++14 -O1 -o "$bin.tmp" -I "$out/gen" "$here/operator.cpp" \
    "$out/gen/ros2_types.cxx" "$out/gen/ros2_typesPubSubTypes.cxx" -lfastrtps -lfastcdr -lpthread >&2
mv "$bin.tmp" "$bin"
echo "$bin"
