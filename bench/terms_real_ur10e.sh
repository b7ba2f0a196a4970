#!/usr/bin/env bash
# The Stribeck term on the real UR10e (docs/identification.md §10 "Real UR10e"): fitted on the 17
# identification logs, the 11 validation logs held out, with the nominal robot.yaml and with the
# corrected model R2 of `ident dynamics` (docs/dynamics.md §7), then the velocity-signal checks on
# R2: the regressor's and the observer's velocity, the velocity window, the deadband, the torque
# timing, and the currents moved one sample earlier / later against the positions.
#
#   bench/terms_real_ur10e.sh [OUT]     # OUT default /tmp/ident_terms_real_ur10e
#   DATA=/path/to/recordings            # the folder holding ur10e/ (default ../shared/data)
#   IDENT=path/to/ident                 # default build/apps/ident/ident
#
# Prints one line per run and joint: tau_c, tau_s of the Stribeck curve, tau_s / tau_c, v_s, the
# breakaway events' tau_s, and the moving R² on the held-out ptp_10_points log (the only held-out
# log with motion: p1..p10 are static poses). About 3 s per run, 17 runs. Then, when built,
# ident_low_speed_friction on R2 (friction around reversals: before / after, by time and travel).
set -euo pipefail
cd "$(dirname "$0")/.."
ident=${IDENT:-build/apps/ident/ident}
data=${DATA:-../shared/data}/ur10e
out=${1:-/tmp/ident_terms_real_ur10e}
[ -d "$data" ] || { echo "terms_real_ur10e.sh: no recordings at $data (set DATA)" >&2; exit 1; }
mkdir -p "$out"

fit_logs() { for f in "$1"/identification/*.csv; do echo --log "$f"; done; }
held_logs() { for f in "$1"/validation/*.csv; do echo --validate "$f"; done; }

# run TAG ROBOT DATADIR [ident friction options...]
run() {
  local tag=$1 robot=$2 dir=$3
  shift 3
  # shellcheck disable=SC2046
  "$ident" friction --robot "$robot" --columns "$data/ur10e.columns.yaml" --drop-invalid-rows \
    --allow-nan $(fit_logs "$dir") $(held_logs "$dir") --out "$out/$tag.yaml" \
    --metrics "$out/$tag.metrics.yaml" "$@" > "$out/$tag.out" 2>&1
  summary "$tag"
}

# One line per joint from the run's stdout (fit table, Stribeck table) and metrics (ptp log).
summary() {
  local t=$1
  awk -v tag="$t" '
    FNR == 1 { file++ }
    file == 1 && /^ j name/ { table++ }
    file == 1 && table == 1 && $1 ~ /^[0-9]+$/ && !($1 in c) { c[$1] = $3; s[$1] = $4 }
    file == 1 && table == 2 && $1 ~ /^[0-9]+$/ && !($1 in v) { v[$1] = $3; ev[$1] = $5 }
    file == 2 && /^  - path: / { ptp = ($0 ~ /ptp_10_points/) }
    file == 2 && ptp && /^        moving: / { n++; r = $0; sub(/.* r2: /, "", r); sub(/,.*/, "", r); r2[n] = r }
    END {
      for (j = 1; j <= 6; ++j) {
        ratio = (s[j] == "" || s[j] == "-") ? "-" : sprintf("%.2f", s[j] / c[j])
        printf "%-14s j%d  tau_c %7s  tau_s %8s  ratio %5s  v_s %8s  events %6s  ptp moving R2 %.4f\n",
               tag, j, c[j], (s[j] == "" ? "-" : s[j]), ratio, (v[j] == "" ? "-" : v[j]),
               (ev[j] == "" ? "-" : ev[j]), r2[j]
      }
    }' "$out/$t.out" "$out/$t.metrics.yaml"
}

nominal=$data/ur10e.robot.yaml
# shellcheck disable=SC2046
"$ident" dynamics --robot "$nominal" --columns "$data/ur10e.columns.yaml" --drop-invalid-rows \
  --allow-nan $(fit_logs "$data") --out "$out/R2.robot.yaml" \
  --validate "$data/validation/ur-20_01_17-ptp_10_points.csv" > "$out/dynamics.out" 2>&1
r2=$out/R2.robot.yaml

run nominal_base "$nominal" "$data"
run nominal_strb "$nominal" "$data" --terms stribeck
run r2_base "$r2" "$data"
run r2_strb "$r2" "$data" --terms stribeck
run r2_reg_logged "$r2" "$data" --terms stribeck --regressor-velocity logged
run r2_window_0.04 "$r2" "$data" --terms stribeck --velocity-window 0.04
run r2_window_0.08 "$r2" "$data" --terms stribeck --velocity-window 0.08
run r2_obs_logged "$r2" "$data" --terms stribeck --observer-velocity logged
run r2_obs_lag "$r2" "$data" --terms stribeck --observer-velocity lag_corrected
run r2_held "$r2" "$data" --terms stribeck --torque-timing held
for eps in 0.002 0.005 0.01 0.02 0.04; do
  run "r2_eps_$eps" "$r2" "$data" --terms stribeck --deadband "$eps"
done

# The currents (columns 14-19) moved one sample earlier (+1) or later (-1) against the rest of the
# row: a timing offset between current and kinematics of a whole 10 ms sample.
for shift in +1 -1; do
  dir=$out/currents$shift
  for sub in identification validation; do
    mkdir -p "$dir/$sub"
    for f in "$data/$sub"/*.csv; do
      awk -F, -v s="$shift" '
        { line[NR] = $0 }
        END {
          first = (s > 0) ? 1 : 2; last = (s > 0) ? NR - 1 : NR
          for (k = first; k <= last; ++k) {
            n = split(line[k], a, ","); split(line[k + s], b, ",")
            for (c = 14; c <= 19; ++c) a[c] = b[c]
            row = a[1]; for (c = 2; c <= n; ++c) row = row "," a[c]
            print row
          }
        }' "$f" > "$dir/$sub/$(basename "$f")"
    done
  done
  run "r2_currents$shift" "$r2" "$dir" --terms stribeck
done

# Friction around reversals from the unfiltered residual of R2 (bench/low_speed_friction.cpp).
lsf=${LOW_SPEED:-build/bench/ident_low_speed_friction}
if [ -x "$lsf" ]; then
  "$lsf" "$r2" "$data/ur10e.columns.yaml" 0.04 "$data"/identification/*.csv | tee "$out/low_speed.txt"
else
  echo "($lsf not built: cmake --build build --target ident_low_speed_friction)"
fi
