#!/usr/bin/env bash
# Issue 16's simulated detection table (docs/detector.md "Measured: simulated arms"): what a new
# user gets from the plain commands, per arm:
#   one 60 s friction run, one 120 s collision-free calibration run, six 120 s collision runs
#   (12 half-sine pulses of 50-300 ms each on a random link 2..n, F = 20, 40, 80 N x 2 seeds,
#   force +-30 %), all with the friction run's true friction (--friction-truth) and the contact
#   torques logged (--truth-columns); then
#   ident friction --robot R --log fr.csv --out fr.yaml
#   ident detect --robot R --friction fr.yaml --log cNN.csv --out ev.csv   [default | --threshold
#     auto --calibration-log cal.csv], each also with --floor 0
# and scores the events against the truth (bench/terms_compare.py detect: detected = an event in
# [onset, end + 0.1 s]; over threshold = the true contact torque exceeds a threshold somewhere;
# false alarms on the collision runs / on the calibration run; delay from the onset).
#
#   bench/detect_eval.sh [OUT]     # OUT default /tmp/ident_detect_eval; IDENT=path/to/ident
#                                  # SEED (default 1611; the Panda uses SEED + 100)
set -euo pipefail
cd "$(dirname "$0")/.."
ident=${IDENT:-build/apps/ident/ident}
out=${1:-/tmp/ident_detect_eval}
seed0=${SEED:-1611}
mkdir -p "$out"
t0=$(date +%s)
: > "$out/runs.txt"
: > "$out/notes.txt"
for r in ur10e panda; do
  model=models/$r/robot.yaml
  s=$seed0
  [ "$r" = panda ] && s=$((seed0 + 100))
  lo=()
  [ "$r" = panda ] && lo=(--log-torque)
  sim() { "$ident" simulate --robot "$model" "${lo[@]}" "$@" > /dev/null; }
  fr=$out/${r}_fr.csv
  [ -f "$fr" ] || sim --excitation friction --duration 60 --seed "$s" --out "$fr"
  truth=(--friction-truth "${fr%.csv}.truth.yaml" --truth-columns)
  cal=$out/${r}_cal.csv
  [ -f "$cal" ] || sim --excitation collision --pulses 0 --duration 120 --seed $((s + 1)) \
    "${truth[@]}" --out "$cal"
  runs=()
  i=2
  for f in 20 40 80; do
    for k in 1 2; do
      c=$out/${r}_c${f}_$k.csv
      [ -f "$c" ] || sim --excitation collision --pulses 12 --pulse-force "$f" --duration 120 \
        --seed $((s + i)) "${truth[@]}" --out "$c"
      runs+=("$c")
      i=$((i + 1))
    done
  done
  "$ident" friction --robot "$model" --log "$fr" --out "$out/${r}_fr.yaml" > /dev/null \
    2>> "$out/notes.txt"
  for th in default auto default_floor0 auto_floor0; do
    opts=(--calibration-log "$cal")
    case $th in
      default) tl="envelopes (default)" ;;
      auto) tl="auto"; opts+=(--threshold auto) ;;
      default_floor0) tl="envelopes, floor 0"; opts+=(--floor 0) ;;
      auto_floor0) tl="auto, floor 0"; opts+=(--threshold auto --floor 0) ;;
    esac
    first=1
    for c in "${runs[@]}"; do
      b=$(basename "${c%.csv}")
      ev=$out/${r}_${th}_$b.events.csv
      met=$out/${r}_${th}_$b.metrics.yaml
      "$ident" detect --robot "$model" --friction "$out/${r}_fr.yaml" --log "$c" "${opts[@]}" \
        --out "$ev" --metrics "$met" > /dev/null 2>> "$out/notes.txt"
      cal_fa=0
      if [ $first = 1 ]; then
        cal_fa=$(awk '/^calibration_false_alarms:/ {print $2}' "$met")
        first=0
      fi
      printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$r" "fitted on the friction run" "$tl" "$ev" \
        "${c%.csv}" "$cal_fa" "$met" "$out/${r}_fr.yaml" >> "$out/runs.txt"
    done
  done
done
python3 bench/terms_compare.py detect "$out" "$out" | tee "$out/table.md"
echo "detect_eval: $(( $(date +%s) - t0 )) s, table in $out/table.md" >&2
