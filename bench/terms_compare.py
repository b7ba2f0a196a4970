#!/usr/bin/env python3
"""Tables of bench/terms_eval.sh: fitted friction.yaml against truth.yaml, and detection scores.

  terms_compare.py fits LOGS FITS SEEDS      # markdown tables, per set: per joint and max
  terms_compare.py detect LOGS DETECT        # detected / missed / false alarms / delay per run

Relative errors are (fit - truth) / |truth|, in %. Per joint the value of largest magnitude over
the seeds is shown (signed); "max" rows take the largest magnitude over joints too. Odd or paper
models only (one parameter set per joint).
"""
import csv
import math
import os
import sys

import yaml


def load(path):
    with open(path) as f:
        return yaml.safe_load(f)


def joints_of(doc):
    """name -> joint mapping of a friction.yaml, or of a truth.yaml's friction block."""
    fr = doc.get("friction", doc)
    if fr.get("model") == "asymmetric":
        sys.exit("terms_compare.py: asymmetric models are not compared")
    return {j["name"]: j for j in fr["joints"]}


def rel(fit, truth):
    if fit is None or truth is None or truth == 0:
        return float("nan")
    return 100.0 * (fit - truth) / abs(truth)


def worst(values):
    """The value of largest magnitude (NaN if there is none)."""
    v = [x for x in values if not math.isnan(x)]
    return max(v, key=abs) if v else float("nan")


def pct(x):
    return "-" if math.isnan(x) else f"{x:+.1f}"


def at(truth_joint, key, t_ref, viscous=None):
    """A truth parameter (coulomb, static, or viscous[i]) at temperature t_ref."""
    p = truth_joint[key] if viscous is None else truth_joint[key][viscous]
    if "temperature" not in truth_joint or t_ref is None:
        return p
    c = truth_joint["temperature"][key] if viscous is None else truth_joint["temperature"][key][viscous]
    return p + c * (t_ref - truth_joint["reference_temperature"])


def temp_coef(joint, key, viscous=None):
    t = joint.get("temperature")
    if t is None:
        return None
    return t[key] if viscous is None else t[key][viscous]


# Per set: (title, term, folder, stem prefix, columns). A column: (label, function(truth joint,
# term fit joint, base fit joint) -> (with, without)), errors in %.
def temperature_columns():
    def tc(tj, w, b):
        t_ref = w.get("reference_temperature")
        truth = at(tj, "coulomb", t_ref)
        return rel(w["coulomb"], truth), rel(b["coulomb"], truth)

    def kc(tj, w, b):
        return rel(temp_coef(w, "coulomb"), temp_coef(tj, "coulomb")), float("nan")

    def ts(tj, w, b):
        truth = at(tj, "static", w.get("reference_temperature"))
        return rel(w["static"], truth), rel(b["static"], truth)

    def ks(tj, w, b):
        return rel(temp_coef(w, "static"), temp_coef(tj, "static")), float("nan")

    def b3(tj, w, b):
        truth = at(tj, "viscous", w.get("reference_temperature"), 2)
        return rel(w["viscous"][2], truth), rel(b["viscous"][2], truth)

    def kb3(tj, w, b):
        return rel(temp_coef(w, "viscous", 2), temp_coef(tj, "viscous", 2)), float("nan")

    return [("tau_c(T_ref)", tc), ("k_c", kc), ("tau_s(T_ref)", ts), ("k_s", ks),
            ("b3(T_ref)", b3), ("k_b3", kb3)]


def load_columns():
    def tc(tj, w, b):
        return rel(w["coulomb"], tj["coulomb"]), rel(b["coulomb"], tj["coulomb"])

    def mu(tj, w, b):
        return rel(w.get("load"), tj["load"]), float("nan")

    def b3(tj, w, b):
        return rel(w["viscous"][2], tj["viscous"][2]), rel(b["viscous"][2], tj["viscous"][2])

    return [("tau_c", tc), ("mu", mu), ("b3", b3)]


def stribeck_columns():
    def tc(tj, w, b):
        return rel(w["coulomb"], tj["coulomb"]), rel(b["coulomb"], tj["coulomb"])

    def ts(tj, w, b):
        return rel(w["static"], tj["static"]), rel(b["static"], tj["static"])

    def vs(tj, w, b):
        v = w.get("stribeck") or {}
        return rel(v.get("velocity"), tj["stribeck"]["velocity"]), float("nan")

    return [("tau_c", tc), ("tau_s", ts), ("v_s", vs)]


def has_without(label):
    """Whether the base model (no term) has this parameter."""
    return not label.startswith(("k_", "mu", "v_s"))


SETS = [
    ("Warm-up (temperature)", "temperature", "warmup", "", temperature_columns()),
    ("Load", "load", "load", "", load_columns()),
    ("Stribeck, delta 2", "stribeck", "stribeck", "", stribeck_columns()),
    ("Stribeck, delta 1.5 (fitted with delta 2)", "stribeck", "stribeck", "d15_",
     stribeck_columns()),
]
ROBOTS = [("ur10e", "UR10e-class"), ("panda", "Panda")]


def fits(logs, out, seeds):
    for title, term, folder, prefix, columns in SETS:
        heads = []
        for label, _ in columns:
            heads.append(f"{label} with")
            if has_without(label):
                heads.append("without")
        print(f"\n#### {title}: relative error, % (largest over seeds {', '.join(seeds)})\n")
        print("| arm | joint | " + " | ".join(heads) + " | held-out moving rms with / without, N·m |")
        print("|---" * (len(heads) + 3) + "|")
        for robot, robot_name in ROBOTS:
            per_joint = {}   # name -> list over columns of (with list, without list); rms lists
            names = []
            for s in seeds:
                stem = f"{robot}_{prefix}s{s}"
                truth = joints_of(load(os.path.join(logs, folder, stem + ".truth.yaml")))
                with_term = joints_of(load(os.path.join(out, folder, stem + ".term.yaml")))
                base = joints_of(load(os.path.join(out, folder, stem + ".base.yaml")))
                metrics = load(os.path.join(out, folder, stem + ".term.metrics.yaml"))
                sel = {j["name"]: j["rms"] for j in metrics["term_selection"]["joints"]}
                for name, tj in truth.items():
                    if name not in per_joint:
                        names.append(name)
                        per_joint[name] = ([([], []) for _ in columns], ([], []))
                    cols, rms = per_joint[name]
                    for (_, fn), (w_list, b_list) in zip(columns, cols):
                        w, b = fn(tj, with_term[name], base[name])
                        w_list.append(w)
                        b_list.append(b)
                    rms[0].append(sel[name][-1])
                    rms[1].append(sel[name][0])
            rows = []
            for name in names:
                cols, rms = per_joint[name]
                cells = []
                for (label, _), (w_list, b_list) in zip(columns, cols):
                    cells.append(worst(w_list))
                    if has_without(label):
                        cells.append(worst(b_list))
                rows.append((name, cells, sum(rms[0]) / len(rms[0]), sum(rms[1]) / len(rms[1])))
            for i, (name, cells, rw, rb) in enumerate(rows):
                print(f"| {robot_name} | {i + 1} | " + " | ".join(pct(c) for c in cells) +
                      f" | {rw:.3g} / {rb:.3g} |")
            maxima = [worst([r[1][c] for r in rows]) for c in range(len(rows[0][1]))]
            ratios = [r[2] / r[3] for r in rows]
            print(f"| **{robot_name}** | **max** | " + " | ".join(pct(c) for c in maxima) +
                  f" | ratio {min(ratios):.2f}-{max(ratios):.2f} |")


def detect(logs, out):
    """Score each run in DETECT/runs.txt: a line 'robot label events.csv truth.yaml [calib_fa]'."""
    print("| arm | friction model (fitted on) | thresholds | contacts | detected | missed | "
          "false alarms (warm / cold calib.) | mean / max delay, ms |")
    print("|---|---|---|---|---|---|---|---|")
    rows = {}
    order = []
    with open(os.path.join(out, "runs.txt")) as f:
        for line in f:
            robot, model, thresholds, events, truth, cal_fa = line.split("\t")
            key = (robot, model, thresholds)
            if key not in rows:
                order.append(key)
                rows[key] = {"contacts": 0, "detected": 0, "fa": 0, "cal_fa": int(cal_fa),
                             "delays": []}
            row = rows[key]
            contacts = load(truth)["contacts"] or []
            windows = [(c["onset"], c["end"] + 0.1) for c in contacts]
            with open(events) as e:
                times = [float(r["t_detect"]) for r in csv.DictReader(e)]
            for t0, t1 in windows:
                hits = [t for t in times if t0 <= t <= t1]
                row["contacts"] += 1
                if hits:
                    row["detected"] += 1
                    row["delays"].append(1000.0 * (min(hits) - t0))
            row["fa"] += sum(1 for t in times if not any(t0 <= t <= t1 for t0, t1 in windows))
    names = dict(ROBOTS)
    for key in order:
        robot, model, thresholds = key
        r = rows[key]
        d = r["delays"]
        delay = f"{sum(d) / len(d):.0f} / {max(d):.0f}" if d else "-"
        print(f"| {names.get(robot, robot)} | {model} | {thresholds} | {r['contacts']} | "
              f"{r['detected']} | {r['contacts'] - r['detected']} | {r['fa']} / {r['cal_fa']} | "
              f"{delay} |")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "fits":
        fits(sys.argv[2], sys.argv[3], sys.argv[4].split())
    elif len(sys.argv) == 4 and sys.argv[1] == "detect":
        detect(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
