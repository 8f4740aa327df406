#!/usr/bin/env bash
# The compile time of `make demo`'s build, per translation unit: configures a fresh build folder
# (default /tmp/tcpcal-compile-times) as `make demo` does, builds the CLI target on every core
# with a compiler launcher that logs each file's wall seconds, and prints the whole build's wall
# and CPU time and the ten slowest files (BENCHMARKS.md, "Build time"). Wall seconds of a file
# are measured with the other core busy, as in a real build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-/tmp/tcpcal-compile-times}
log="$build/compile-times.log"
rm -rf "$build"
mkdir -p "$build"
launcher="$build/timed-compile"
cat >"$launcher" <<'LAUNCHER'
#!/usr/bin/env bash
start=$(date +%s.%N)
"$@"
rc=$?
end=$(date +%s.%N)
out=""
prev=""
for a in "$@"; do
  if [ "$prev" = "-c" ]; then out="$a"; fi
  prev="$a"
done
echo "$start $end $out" >>"$TCPCAL_COMPILE_LOG"
exit $rc
LAUNCHER
chmod +x "$launcher"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTCPCAL_REQUIRE_TESTS=OFF \
  -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" >/dev/null
export TCPCAL_COMPILE_LOG="$log"
TIMEFORMAT="%R %U %S"
{ time cmake --build "$build" -j "$(nproc)" --target tcpcal_cli >"$build/build.log" 2>&1; } \
  2>"$build/time.txt"
read -r wall user sys <"$build/time.txt"
echo "build of tcpcal_cli on $(nproc) cores: $wall s wall, $(echo "$user + $sys" | bc) s CPU," \
  "$(wc -l <"$log") translation units"
echo "ten slowest translation units (s wall):"
awk -v root="$PWD/" '{ f = $3; sub(root, "", f); printf "%8.1f  %s\n", $2 - $1, f }' "$log" |
  sort -rn | head -10
