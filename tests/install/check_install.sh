#!/usr/bin/env bash
# Installs ident into a scratch prefix, moves the prefix (the package must be relocatable), and
# as a consumer of the moved package (find_package(ident)):
#  1. checks the package: no path of the build machine in its CMake files, exactly the headers of
#     the exported targets, each compiling alone; ident::runtime's link closure without the log
#     reader or Ceres (tests/install/consumer);
#  2. builds examples/: detector_loop (ident::runtime + ident::io), controller_plugin (a SHARED
#     library linking ident::runtime alone) and plugin_host, and checks the plugin's .so: no
#     Ceres (nor glog/gflags) in its dependencies or symbols, no symbol of the ident::io or
#     ident::offline archives;
#  3. runs the example's 1 kHz loop and the plugin over the same shipped dataset: same events.
# Args: <build dir> <source dir> <ident binary>
set -euo pipefail
build=$1 src=$2 ident=$3
work=$build/test-scratch/install-$$
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
cmake --install "$build" --prefix "$work/staged" >/dev/null
mv "$work/staged" "$work/prefix"
prefix=$work/prefix
cmakedir=$(dirname "$(find "$prefix" -name identConfig.cmake)")

# 1. The package.
if grep -rnF -e "$src" -e "$build" -e "$work/staged" "$cmakedir"; then
  fail "build-machine path in the package"
fi
if grep -rnE '"/(usr|opt|home|work)/' "$cmakedir"; then fail "absolute path in the package"; fi
headers=$(cd "$prefix/include" && find ident -name '*.hpp' | sort)
echo "installed headers:" $headers
for part in fit payload/payload_fit report sim; do
  if grep -q "^ident/$part" <<<"$headers"; then fail "installed a header of ident/$part (not exported)"; fi
done
for h in ident/runtime/detector.hpp ident/io/log_reader.hpp ident/observe/observer_run.hpp; do
  grep -qx "$h" <<<"$headers" || fail "missing $h"
done
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DIDENT_HEADERS="$(paste -sd';' <<<"$headers")" | grep "ident::runtime links"
cmake --build "$work/consumer" -j2 >/dev/null

# 2. The examples, the plugin.
cmake -S "$src/examples" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example" -j2 >/dev/null
so=$work/example/libcontroller_plugin.so
[[ -f $so ]] || fail "no $so"
if ldd "$so" | grep -iE 'ceres|glog|gflags'; then fail "the plugin depends on Ceres"; fi
if nm -C "$so" | grep -E 'ceres::|google::'; then fail "the plugin holds Ceres symbols"; fi
# Every function and object the io and offline archives define (strong symbols; inline and
# template code, weak, may be in both): none may be in the plugin.
nm --defined-only --extern-only "$prefix"/lib*/libident_io.a "$prefix"/lib*/libident_offline.a 2>/dev/null |
  awk 'NF == 3 && $2 ~ /^[TDBR]$/ {print $3}' | sort -u >"$work/offline.syms"
[[ $(wc -l <"$work/offline.syms") -gt 20 ]] || fail "could not list the io/offline symbols"
nm --defined-only "$so" | awk 'NF == 3 {print $3}' | sort -u >"$work/plugin.syms"
if comm -12 "$work/offline.syms" "$work/plugin.syms" | c++filt | grep .; then
  fail "the plugin holds symbols of ident::io / ident::offline"
fi
nm -D --defined-only "$so" | grep -q ' T ident_detector_update$' || fail "plugin entry points not exported"
echo "plugin: $(wc -l <"$work/plugin.syms") symbols, none of the $(wc -l <"$work/offline.syms") of io/offline; needs: $(ldd "$so" | awk '{print $1}' | tr '\n' ' ')"

# 3. Run both over the collision dataset.
"$ident" friction --robot "$src/models/ur10e/robot.yaml" --log "$src/datasets/ur10e_friction.csv" --out "$work/friction.yaml" >/dev/null 2>&1
args=("$src/models/ur10e/robot.yaml" "$work/friction.yaml" "$src/datasets/ur10e_collision.csv" 6)
out=$("$work/example/detector_loop" "${args[@]}")
echo "$out"
# The dataset has 5 contact pulses (datasets/README.md); the loop must report at least one and end.
grep -q "collision(s) in 6295 cycles" <<<"$out"
grep -q "^collision at" <<<"$out"
plugin_out=$("$work/example/plugin_host" "$so" "${args[@]}")
echo "$plugin_out" | tail -1
[[ $(tail -1 <<<"$plugin_out") == $(tail -1 <<<"$out") ]] || fail "the plugin and the loop disagree"
[[ $(grep -c '^collision at' <<<"$plugin_out") == $(grep -c '^collision at' <<<"$out") ]] || fail "event count differs"
rm -rf "$work"
