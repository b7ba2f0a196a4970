#!/usr/bin/env bash
# Issue 19's simulated measurements (docs/identification.md §10 "Simulated arms", docs/detector.md
# "Friction that changes"): on the logs of bench/terms_logs.sh (generated if missing),
#  1. per set (warmup, load, stribeck, stribeck delta 1.5), robot and seed: `ident friction` with
#     and without the set's term, held out on the same truth's other motion (heldout/), and the
#     fitted friction.yaml compared with truth.yaml per joint (bench/terms_compare.py fits);
#  2. detection on three warm (45 °C) contact logs with the cold logs' friction truth: friction
#     without the term fitted cold, without it fitted on the warm-up, and with the temperature term
#     fitted on the warm-up; thresholds from friction.yaml's envelopes (default) and calibrated on
#     the cold contact-free log (--threshold auto --calibration-log), each also with --floor 0;
#     detected / missed / false alarms / delay (bench/terms_compare.py detect).
#
#   bench/terms_eval.sh [LOGS [OUT]]   # LOGS default /tmp/ident_terms_logs, OUT /tmp/ident_terms_eval
#                                      # IDENT=path/to/ident, SEEDS as for terms_logs.sh
# Prints the markdown tables (also in OUT/tables.md). ~1 min on 2 cores once the logs exist.
set -euo pipefail
cd "$(dirname "$0")/.."
ident=${IDENT:-build/apps/ident/ident}
logs=${1:-/tmp/ident_terms_logs}
out=${2:-/tmp/ident_terms_eval}
seeds=${SEEDS:-"21 22 23"}
last=$(echo "$seeds" | awk '{print $NF}')
if [ ! -f "$logs/detect/panda_warmup_fit.csv" ] ||
   [ ! -f "$logs/heldout/stribeck/panda_d15_s$last.csv" ]; then
  IDENT=$ident SEEDS=$seeds bench/terms_logs.sh "$logs"
fi
mkdir -p "$out"/{warmup,load,stribeck,detect}
t0=$(date +%s)
: > "$out/notes.txt"   # the notes and errors of every run
fit() {
  "$ident" friction "$@" > /dev/null 2>> "$out/notes.txt" ||
    { echo "terms_eval: ident friction $* failed; $out/notes.txt has its error" >&2; exit 1; }
}

# 1. Fits with and without each term.
for r in ur10e panda; do
  model=models/$r/robot.yaml
  for s in $seeds; do
    for set in warmup:temperature:${r}_s$s load:load:${r}_s$s stribeck:stribeck:${r}_s$s \
               stribeck:stribeck:${r}_d15_s$s; do
      IFS=: read -r folder term stem <<< "$set"
      log=$logs/$folder/$stem.csv
      held=$logs/heldout/$folder/$stem.csv
      fit --robot "$model" --log "$log" --out "$out/$folder/$stem.base.yaml"
      fit --robot "$model" --log "$log" --terms "$term" --validate "$held" \
        --out "$out/$folder/$stem.term.yaml" --metrics "$out/$folder/$stem.term.metrics.yaml"
    done
  done
done

# 2. Detection, warm, with one friction truth throughout.
d=$logs/detect
o=$out/detect
: > "$o/runs.txt"
for r in ur10e panda; do
  model=models/$r/robot.yaml
  fit --robot "$model" --log "$d/${r}_cold_fit.csv" --out "$o/${r}_base_cold.yaml"
  fit --robot "$model" --log "$d/${r}_warmup_fit.csv" --out "$o/${r}_base_warmup.yaml"
  fit --robot "$model" --log "$d/${r}_warmup_fit.csv" --terms temperature \
    --out "$o/${r}_temperature_warmup.yaml"
  for f in base_cold:"none (cold fit log)" base_warmup:"none (warm-up log)" \
           temperature_warmup:"temperature (warm-up log)"; do
    name=${f%%:*}
    label=${f#*:}
    for th in default auto default_floor0 auto_floor0; do
      opts=(--calibration-log "$d/${r}_cold_calib.csv")
      case $th in
        default) tl="envelopes" ;;
        auto) tl="auto, cold calib."; opts+=(--threshold auto) ;;
        default_floor0) tl="envelopes, floor 0"; opts+=(--floor 0) ;;
        auto_floor0) tl="auto, cold calib., floor 0"; opts+=(--threshold auto --floor 0) ;;
      esac
      for w in warm_contacts warm_contacts_2 warm_contacts_3; do
        ev=$o/${r}_${name}_${th}_$w.events.csv
        "$ident" detect --robot "$model" --friction "$o/${r}_$name.yaml" --log "$d/${r}_$w.csv" \
          "${opts[@]}" --out "$ev" --metrics "$o/${r}_${name}_${th}_$w.metrics.yaml" \
          > /dev/null 2>> "$out/notes.txt"
        # The calibration log's false alarms (the same for the three warm logs): count once.
        cal_fa=0
        if [ "$w" = warm_contacts ]; then
          cal_fa=$(awk '/^calibration_false_alarms:/ {print $2}' \
            "$o/${r}_${name}_${th}_$w.metrics.yaml")
        fi
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$r" "$label" "$tl" "$ev" "$d/${r}_$w" \
          "$cal_fa" "$o/${r}_${name}_${th}_$w.metrics.yaml" "$o/${r}_$name.yaml" >> "$o/runs.txt"
      done
    done
  done
done

{
  echo "Fits (bench/terms_eval.sh, seeds $seeds, held out: heldout/ of the same truth)"
  python3 bench/terms_compare.py fits "$logs" "$out" "$seeds"
  echo
  echo "Detection on $d/<robot>_warm_contacts{,_2,_3}.csv (45 °C, 5 contacts each)"
  echo
  python3 bench/terms_compare.py detect "$logs" "$o"
} | tee "$out/tables.md"
echo "terms_eval: $(( $(date +%s) - t0 )) s, tables in $out/tables.md" >&2
