#!/usr/bin/env bash
# Simulated data sets for issue 19 (friction that changes; docs/simulator.md "Friction that
# changes"): UR10e-class and Panda logs with a known warm-up, load and Stribeck truth, and a cold /
# warm pair with contacts for the detection check. Each log has its truth.yaml beside it
# (ident-truth/1, friction.yaml's keys), which the fits are compared with key by key.
#
#   bench/terms_logs.sh [OUT]      # OUT default /tmp/ident_terms_logs; IDENT=path/to/ident
#
# Sets (SEEDS: 3 per set by default, e.g. SEEDS="21 22 23 24 25"):
#   warmup/<robot>_s<seed>.csv      20 °C rise per joint (25 -> 45 °C, time constant a third of
#                                   the log), friction -20 % over it (k = -0.01 /°C, T_ref 25 °C)
#   load/<robot>_s<seed>.csv        load-dependent Coulomb, mu = 0.02 (no temperature model)
#   stribeck/<robot>_s<seed>.csv    Stribeck dip, v_s 0.02-0.05 rad/s drawn, exponent 2;
#                                   stribeck/<robot>_d15_s<seed>.csv with exponent 1.5
#   heldout/<set>/<name>.csv        for each log above, another motion and noise (seed + 50) with
#                                   the same friction truth (--friction-truth) and temperatures:
#                                   the held-out log of its fit (another seed's log has another truth)
#   detect/<robot>_cold_fit.csv     25 °C, friction excitation: fit the friction here
#   detect/<robot>_cold_calib.csv   25 °C, collision excitation without contacts: calibrate here
#   detect/<robot>_warm_contacts.csv 45 °C (friction -20 %), 5 contacts: detect here; the same
#                                   friction truth as the cold logs (--friction-truth); with the
#                                   true friction and contact torque columns (--truth-columns)
#   detect/<robot>_warm_contacts_<k>.csv k = 2, 3: two more such logs (other seeds, 5 contacts each)
#   detect/<robot>_warmup_fit.csv   the warm-up of warmup/ (25 -> 45 °C) with the cold logs'
#                                   friction truth: fit the temperature term here
# Deterministic: the same binary and seeds give the same bytes.
set -euo pipefail
cd "$(dirname "$0")/.."
ident=${IDENT:-build/apps/ident/ident}
out=${1:-/tmp/ident_terms_logs}
seeds=${SEEDS:-"21 22 23"}
duration=${DURATION:-180}      # s per fit log
mkdir -p "$out"/{warmup,load,stribeck,detect} "$out"/heldout/{warmup,load,stribeck}
t0=$(date +%s)

# Per robot: its model, how the drive torque is logged (the Panda has no drive gains).
robots="ur10e panda"
log_opt() { if [ "$1" = panda ]; then echo --log-torque; fi; }
sim() { "$ident" simulate "$@" > /dev/null; }

warm=(--temperature-start 25 --temperature-rise 20 --warmup-time $((duration / 3))
      --temperature-coefficient -0.01 --reference-temperature 25)
for r in $robots; do
  model=models/$r/robot.yaml
  for s in $seeds; do
    common=(--robot "$model" --excitation friction --duration "$duration" --log-every 10
            --seed "$s" $(log_opt "$r"))
    sim "${common[@]}" "${warm[@]}" --out "$out/warmup/${r}_s$s.csv"
    sim "${common[@]}" --load-friction 0.02 --out "$out/load/${r}_s$s.csv"
    sim "${common[@]}" --stribeck --out "$out/stribeck/${r}_s$s.csv"
    sim "${common[@]}" --stribeck --stribeck-exponent 1.5 --out "$out/stribeck/${r}_d15_s$s.csv"
    held=(--robot "$model" --excitation friction --duration "$duration" --log-every 10
          --seed $((s + 50)) $(log_opt "$r"))
    for f in warmup/${r}_s$s load/${r}_s$s stribeck/${r}_s$s stribeck/${r}_d15_s$s; do
      extra=()
      if [ "${f%%/*}" = warmup ]; then extra=("${warm[@]}"); fi
      sim "${held[@]}" "${extra[@]}" --friction-truth "$out/$f.truth.yaml" \
        --out "$out/heldout/$f.csv"
    done
  done

  # Detection: fit and calibrate cold, detect warm with the same friction truth.
  d=$out/detect
  s=$(echo "$seeds" | awk '{print $1}')
  cold=(--temperature-start 25 --temperature-rise 0 --temperature-coefficient -0.01
        --reference-temperature 25 $(log_opt "$r"))
  sim --robot "$model" --excitation friction --duration "$duration" --log-every 10 --seed "$s" \
    "${cold[@]}" --out "$d/${r}_cold_fit.csv"
  sim --robot "$model" --excitation collision --duration 60 --log-every 4 --seed $((s + 100)) \
    --pulses 0 "${cold[@]}" --friction-truth "$d/${r}_cold_fit.truth.yaml" \
    --out "$d/${r}_cold_calib.csv"
  sim --robot "$model" --excitation collision --duration 60 --log-every 4 --seed $((s + 200)) \
    --pulses 5 --temperature-start 45 --temperature-rise 0 $(log_opt "$r") --truth-columns \
    --friction-truth "$d/${r}_cold_fit.truth.yaml" --out "$d/${r}_warm_contacts.csv"
  for k in 2 3; do
    sim --robot "$model" --excitation collision --duration 60 --log-every 4 \
      --seed $((s + 200 + k)) --pulses 5 --temperature-start 45 --temperature-rise 0 \
      $(log_opt "$r") --truth-columns --friction-truth "$d/${r}_cold_fit.truth.yaml" \
      --out "$d/${r}_warm_contacts_$k.csv"
  done
  sim --robot "$model" --excitation friction --duration "$duration" --log-every 10 \
    --seed $((s + 300)) "${warm[@]}" $(log_opt "$r") \
    --friction-truth "$d/${r}_cold_fit.truth.yaml" --out "$d/${r}_warmup_fit.csv"
done
echo "wrote $(find "$out" -name '*.csv' | wc -l) logs (+ truth.yaml each) under $out" \
     "in $(( $(date +%s) - t0 )) s"
