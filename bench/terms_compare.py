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


def param(joint, key, coefficients=False):
    """coulomb, static, or visc (b1 + b2 + b3: the viscous friction at 1 rad/s) of a joint, or with
    coefficients its temperature coefficient (None without the term)."""
    j = joint.get("temperature") if coefficients else joint
    if j is None:
        return None
    return sum(j["viscous"]) if key == "visc" else j[key]


def at(truth_joint, key, t):
    """A truth parameter (coulomb, static, visc) at temperature t, °C."""
    p = param(truth_joint, key)
    if "temperature" not in truth_joint or t is None:
        return p
    return p + param(truth_joint, key, True) * (t - truth_joint["reference_temperature"])


def temperature_range(log):
    """(min, max) over the joints' temp<j> columns of a log."""
    lo, hi = math.inf, -math.inf
    with open(log) as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        head = next(rows)
        cols = [i for i, h in enumerate(head) if h.startswith("temp")]
        for r in rows:
            for i in cols:
                lo, hi = min(lo, float(r[i])), max(hi, float(r[i]))
    return lo, hi


# Per set: (title, term, folder, stem prefix, columns). A column: (label, function(truth joint,
# term fit joint, base fit joint) -> (with, without)), errors in %.
def temperature_columns():
    def at_ref(key):
        def f(tj, w, b, ctx):
            truth = at(tj, key, w.get("reference_temperature"))
            return rel(param(w, key), truth), rel(param(b, key), truth)
        return f

    def coefficient(key):
        def f(tj, w, b, ctx):
            return rel(param(w, key, True), param(tj, key, True)), float("nan")
        return f

    def ends(tj, w, b, ctx):
        # The base model's Coulomb against the truth at the coldest and warmest sample.
        return float("nan"), worst([rel(b["coulomb"], at(tj, "coulomb", t)) for t in ctx["T"]])

    return [("tau_c(T_ref)", at_ref("coulomb")), ("k_c", coefficient("coulomb")),
            ("tau_c at T_min, T_max", ends), ("tau_s(T_ref)", at_ref("static")),
            ("k_s", coefficient("static")), ("visc(T_ref)", at_ref("visc")),
            ("k_visc", coefficient("visc"))]


def load_columns():
    def tc(tj, w, b, ctx):
        return rel(w["coulomb"], tj["coulomb"]), rel(b["coulomb"], tj["coulomb"])

    def mu(tj, w, b, ctx):
        return rel(w.get("load"), tj["load"]), float("nan")

    def visc(tj, w, b, ctx):
        t = param(tj, "visc")
        return rel(param(w, "visc"), t), rel(param(b, "visc"), t)

    return [("tau_c", tc), ("mu", mu), ("visc", visc)]


def stribeck_columns():
    def tc(tj, w, b, ctx):
        return rel(w["coulomb"], tj["coulomb"]), rel(b["coulomb"], tj["coulomb"])

    def ts(tj, w, b, ctx):
        return rel(w["static"], tj["static"]), rel(b["static"], tj["static"])

    def vs(tj, w, b, ctx):
        v = w.get("stribeck") or {}
        return rel(v.get("velocity"), tj["stribeck"]["velocity"]), float("nan")

    def visc(tj, w, b, ctx):
        t = param(tj, "visc")
        return rel(param(w, "visc"), t), rel(param(b, "visc"), t)

    return [("tau_c", tc), ("tau_s", ts), ("v_s", vs), ("visc", visc)]


def has_with(label):
    """Whether the model with the term has this column."""
    return label != "tau_c at T_min, T_max"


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
            if has_with(label):
                heads.append(f"{label} with")
            if has_without(label):
                heads.append("without" if has_with(label) else f"without: {label}")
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
                ctx = {"T": temperature_range(os.path.join(logs, folder, stem + ".csv"))
                       if term == "temperature" else ()}
                for name, tj in truth.items():
                    if name not in per_joint:
                        names.append(name)
                        per_joint[name] = ([([], []) for _ in columns], ([], []))
                    cols, rms = per_joint[name]
                    for (_, fn), (w_list, b_list) in zip(columns, cols):
                        w, b = fn(tj, with_term[name], base[name], ctx)
                        w_list.append(w)
                        b_list.append(b)
                    rms[0].append(sel[name][-1])
                    rms[1].append(sel[name][0])
            rows = []
            for name in names:
                cols, rms = per_joint[name]
                cells = []
                for (label, _), (w_list, b_list) in zip(columns, cols):
                    if has_with(label):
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


def read_log(path):
    """Columns of a CSV log by name, as lists of floats."""
    with open(path) as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        head = next(rows)
        cols = {h: [] for h in head}
        for r in rows:
            for h, v in zip(head, r):
                cols[h].append(float(v))
    return cols


def over_threshold(log, contact, metrics, friction):
    """Whether the true contact torque (tau_c<j>) exceeds the detector's threshold on some joint
    in the contact's window: th_rest with |dq| at most the deadband, else moving + slope |dq|
    (the detector's own rest/moving split also uses dq_des: approximate at the switch)."""
    eps = friction["velocity_deadband"]
    for j, th in enumerate(m["threshold"] for m in metrics["joints"]):
        tc, dq = log[f"tau_c{j + 1}"], log[f"dq{j + 1}"]
        for k, t in enumerate(log["t"]):
            if contact["onset"] <= t <= contact["end"]:
                v = abs(dq[k])
                limit = th["rest"] if v <= eps[j] else th["moving"] + th["slope"] * v
                if abs(tc[k]) > limit:
                    return True
    return False


def detect(logs, out):
    """Score each run of DETECT/runs.txt, a tab-separated line per (run, warm log): robot, model,
    thresholds, events.csv, the log without .csv, calibration false alarms (counted on one log of
    the run), detect's metrics.yaml, friction.yaml."""
    print("| arm | friction model (fitted on) | thresholds | contacts | over threshold | detected | "
          "missed | false alarms (warm / cold calib.) | mean / max delay, ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = {}
    order = []
    logs_read = {}
    with open(os.path.join(out, "runs.txt")) as f:
        for line in f:
            robot, model, thresholds, events, log, cal_fa, metrics, friction = \
                line.rstrip("\n").split("\t")
            key = (robot, model, thresholds)
            if key not in rows:
                order.append(key)
                rows[key] = {"contacts": 0, "over": 0, "detected": 0, "fa": 0, "cal_fa": 0,
                             "delays": []}
            row = rows[key]
            row["cal_fa"] += int(cal_fa)
            if log not in logs_read:
                logs_read[log] = read_log(log + ".csv")
            contacts = load(log + ".truth.yaml")["contacts"] or []
            m, fr = load(metrics), load(friction)
            windows = [(c["onset"], c["end"] + 0.1) for c in contacts]
            with open(events) as e:
                times = [float(r["t_detect"]) for r in csv.DictReader(e)]
            for c, (t0, t1) in zip(contacts, windows):
                hits = [t for t in times if t0 <= t <= t1]
                row["contacts"] += 1
                row["over"] += over_threshold(logs_read[log], c, m, fr)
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
              f"{r['over']} | {r['detected']} | {r['contacts'] - r['detected']} | "
              f"{r['fa']} / {r['cal_fa']} | {delay} |")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "fits":
        fits(sys.argv[2], sys.argv[3], sys.argv[4].split())
    elif len(sys.argv) == 4 and sys.argv[1] == "detect":
        detect(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
