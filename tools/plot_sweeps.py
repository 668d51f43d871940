#!/usr/bin/python3
"""Aggregate sweeps of `skinaid experiment` runs: across seeds, and one-at-a-time sensitivity.

    /usr/bin/python3 tools/plot_sweeps.py seeds DIR [--no-plots]
    /usr/bin/python3 tools/plot_sweeps.py sensitivity DIR [--no-plots]
    /usr/bin/python3 tools/plot_sweeps.py delays DIR [--no-plots]

seeds: DIR/seed-*/summary.json (written by `skinaid experiment --seeds LIST`, or by any runs put
there, e.g. merged Slurm runs). For every condition against the reference: the change in median
completion time and in collisions per trial, per seed, then their median and 10-90 % range
across seeds. Writes DIR/seeds.csv, DIR/seeds.md (printed) and DIR/plots/seeds.png.

sensitivity: DIR/baseline/ and DIR/<param>@<factor>/ (written by `skinaid experiment
sensitivity`; each holds summary.json and sweep.json). For every condition against the
reference, how its change in median completion time and in collisions moves when one
population parameter is scaled. Writes DIR/sensitivity.csv, DIR/sensitivity.md (printed) and
DIR/plots/sensitivity.png (a tornado plot per condition).

delays: DIR/delay-*/ (written by `skinaid experiment --delays LIST`; each holds summary.json,
sweep.json and trials.csv). Per condition and mean delay: the median completion time, the
sub-movements and collisions per measured trial; and Ferrell's (1965) move-and-wait form
T(d) = T0 + N d fitted to the medians, whose slope N is the number of delay-long waits a trial
costs, set against the sub-movements counted. Writes DIR/delays.csv, DIR/delays.md (printed)
and DIR/plots/delays.png.

Changes are relative: median(condition) / median(reference) - 1, and collisions per trial
likewise (nan when the reference had none). Bad input exits 2 with `plot_sweeps: FILE: what`.
Uses Debian's matplotlib and numpy: run it with /usr/bin/python3.
"""
import csv
import glob
import json
import math
import os
import sys

PROG = "plot_sweeps"


def fail(path, what):
    print(f"{PROG}: {path}: {what}", file=sys.stderr)
    sys.exit(2)


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(path, f"cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        fail(path, f"not valid JSON (line {e.lineno}: {e.msg})")


def changes(path):
    """{condition: (time change, collision change, collisions/trial, reference collisions/trial)}"""
    s = load_json(path)
    try:
        ref = s["reference"]
        res = s["results"]
        ref_coll = res[ref]["overall"]["collisions_per_trial"]
        out = {}
        for cond, r in res.items():
            if cond == ref:
                continue
            o = r["overall"]
            rel = o["relative_change"]
            coll = o["collisions_per_trial"]
            cc = coll / ref_coll - 1.0 if ref_coll and ref_coll > 0 else float("nan")
            out[cond] = (float(rel) if rel is not None else float("nan"), cc, coll, ref_coll)
        return ref, out
    except (KeyError, TypeError) as e:
        fail(path, f"not a skinaid experiment summary (missing {e})")


def quantile(v, q):
    v = sorted(x for x in v if not math.isnan(x))
    if not v:
        return float("nan")
    pos = q * (len(v) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def pct(x):
    return "nan" if math.isnan(x) else f"{100.0 * x:+.1f} %"


def write_csv(d, name, rows):
    """DIR/name: the rows (dicts of the same keys) as CSV."""
    with open(os.path.join(d, name), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def write_md(d, name, lines):
    """DIR/name: the lines as a Markdown file, also printed."""
    md = "\n".join(lines) + "\n"
    with open(os.path.join(d, name), "w") as f:
        f.write(md)
    print(md)


def seeds(d, plots):
    dirs = sorted(glob.glob(os.path.join(d, "seed-*")),
                  key=lambda p: int(p.rsplit("-", 1)[1]) if p.rsplit("-", 1)[1].isdigit() else 0)
    if not dirs:
        fail(d, "no seed-*/ directories (run `skinaid experiment --seeds LIST --out DIR`)")
    rows, ref = [], None
    for sd in dirs:
        seed = sd.rsplit("-", 1)[1]
        r, ch = changes(os.path.join(sd, "summary.json"))
        ref = ref or r
        for cond, (t, c, coll, rc) in ch.items():
            rows.append({"seed": seed, "condition": cond, "time_change": t, "collision_change": c,
                         "collisions_per_trial": coll, "reference_collisions_per_trial": rc})
    write_csv(d, "seeds.csv", rows)
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    lines = [f"# Across seeds ({len(dirs)} seeds, reference `{ref}`)", "",
             "Change against the reference per seed; median and 10-90 % range across seeds.", "",
             "| condition | seeds | completion time: median | 10-90 % | seeds faster "
             "| collisions: median | 10-90 % |",
             "|---|---|---|---|---|---|---|"]
    for cond in conds:
        t = [r["time_change"] for r in rows if r["condition"] == cond]
        c = [r["collision_change"] for r in rows if r["condition"] == cond]
        faster = sum(1 for x in t if x < 0)
        lines.append(f"| {cond} | {len(t)} | {pct(quantile(t, 0.5))} | {pct(quantile(t, 0.1))} .. "
                     f"{pct(quantile(t, 0.9))} | {faster}/{len(t)} | {pct(quantile(c, 0.5))} | "
                     f"{pct(quantile(c, 0.1))} .. {pct(quantile(c, 0.9))} |")
    write_md(d, "seeds.md", lines)
    if plots:
        plt = pyplot()
        fig, axes = plt.subplots(1, 2, figsize=(10, 0.6 * len(conds) + 2.2), sharey=True)
        for ax, key, title in ((axes[0], "time_change", "median completion time"),
                               (axes[1], "collision_change", "collisions per trial")):
            for y, cond in enumerate(conds):
                v = [100 * r[key] for r in rows if r["condition"] == cond and not math.isnan(r[key])]
                ax.scatter(v, [y] * len(v), s=14, alpha=0.6, color="#377eb8")
                if v:
                    lo, mid, hi = (100 * quantile([x / 100 for x in v], q) for q in (0.1, 0.5, 0.9))
                    ax.plot([lo, hi], [y, y], color="k", lw=2)
                    ax.plot([mid], [y], "D", color="k")
            ax.axvline(0, color="0.5", lw=1)
            ax.set_xlabel(f"change in {title} vs {ref} [%]")
            ax.set_yticks(range(len(conds)), conds)
        fig.suptitle(f"{len(dirs)} seeds: per-seed change (dots), median (diamond), 10-90 % (bar)")
        save(fig, d, "seeds.png")


def measured_counts(path):
    """{condition: (measured trials, sub-movements per trial, collisions per trial)} of trials.csv"""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    except OSError as e:
        fail(path, f"cannot read ({e.strerror})")
    out = {}
    for lineno, r in enumerate(rows, start=2):
        try:
            if r["phase"] != "measure":
                continue
            n, s, c = out.get(r["condition"], (0, 0, 0))
            out[r["condition"]] = (n + 1, s + int(r["submovements"]), c + int(r["collisions"]))
        except (KeyError, TypeError, ValueError) as e:
            fail(path, f"data row {lineno}: expected phase, condition, submovements, collisions "
                       f"({e})")
    return {k: (n, s / n, c / n) for k, (n, s, c) in out.items() if n > 0}


def fit_line(xs, ys):
    """Least squares y = a + b x: (a, b), or (nan, nan) with fewer than two distinct x."""
    pts = [(x, y) for x, y in zip(xs, ys) if not math.isnan(y)]
    if len({x for x, _ in pts}) < 2:
        return float("nan"), float("nan")
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    b = sum((x - mx) * (y - my) for x, y in pts) / sxx
    return my - b * mx, b


def delays(d, plots):
    runs = []
    for rd in glob.glob(os.path.join(d, "delay-*")):
        sw = load_json(os.path.join(rd, "sweep.json"))
        if not isinstance(sw, dict) or not isinstance(sw.get("delay"), (int, float)):
            fail(os.path.join(rd, "sweep.json"), "expected a number 'delay'")
        s = load_json(os.path.join(rd, "summary.json"))
        try:
            medians = {c: float(r["overall"]["median_s"]) for c, r in s["results"].items()}
        except (KeyError, TypeError, ValueError) as e:
            fail(os.path.join(rd, "summary.json"), f"not a skinaid experiment summary ({e})")
        runs.append((float(sw["delay"]), medians, measured_counts(os.path.join(rd, "trials.csv"))))
    if not runs:
        fail(d, "no delay-*/ directories (run `skinaid experiment --delays LIST --out DIR`)")
    runs.sort(key=lambda r: r[0])
    conds = list(dict.fromkeys(c for _, m, _ in runs for c in m))
    rows = []
    for delay, medians, counts in runs:
        for cond in conds:
            n, subs, coll = counts.get(cond, (0, float("nan"), float("nan")))
            rows.append({"delay_s": delay, "condition": cond, "trials": n,
                         "median_s": medians.get(cond, float("nan")),
                         "submovements_per_trial": subs, "collisions_per_trial": coll})
    write_csv(d, "delays.csv", rows)
    lines = [f"# Completion time against delay ({len(runs)} mean delays)", "",
             "Measured trials; median completion time (time + penalty), sub-movements and "
             "collisions per trial.", "",
             "| condition | mean delay | trials | median | sub-movements / trial "
             "| collisions / trial |", "|---|---|---|---|---|---|"]
    fits = {}
    for cond in conds:
        rs = [r for r in rows if r["condition"] == cond]
        for r in rs:
            lines.append(f"| {cond} | {r['delay_s']:g} s | {r['trials']} | {r['median_s']:.2f} s | "
                         f"{r['submovements_per_trial']:.2f} | {r['collisions_per_trial']:.3f} |")
        fits[cond] = fit_line([r["delay_s"] for r in rs], [r["median_s"] for r in rs])
    lines += ["", "Ferrell's move-and-wait form T(d) = T0 + N d, least squares over the delays:", "",
              "| condition | T0 | N (waits per trial) | sub-movements / trial (range) "
              "| T(0.225 s) / T0 - 1 |", "|---|---|---|---|---|"]
    for cond in conds:
        t0, n = fits[cond]
        subs = [r["submovements_per_trial"] for r in rows
                if r["condition"] == cond and not math.isnan(r["submovements_per_trial"])]
        rng = f"{min(subs):.1f} .. {max(subs):.1f}" if subs else "-"
        inc = pct(n * 0.225 / t0) if t0 and not math.isnan(t0) else "nan"
        lines.append(f"| {cond} | {t0:.2f} s | {n:.1f} | {rng} | {inc} |")
    lines += ["", "MacKenzie & Ware (1993) measured +64 % movement time at 225 ms lag in Fitts "
              "tasks with a mouse (no teleoperation, no penalty); the last column is the same "
              "ratio from the fit.", ""]
    write_md(d, "delays.md", lines)
    if plots:
        plt = pyplot()
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        xs = [r[0] for r in runs]
        for cond in conds:
            rs = [r for r in rows if r["condition"] == cond]
            line = axes[0].plot([r["delay_s"] for r in rs], [r["median_s"] for r in rs], "o",
                                label=cond)[0]
            t0, n = fits[cond]
            if not math.isnan(n):
                axes[0].plot([min(xs), max(xs)], [t0 + n * min(xs), t0 + n * max(xs)], "-",
                             color=line.get_color(), lw=1, label=f"{cond}: {t0:.1f} s + {n:.1f} d")
            axes[1].plot([r["delay_s"] for r in rs], [r["submovements_per_trial"] for r in rs],
                         "o-", color=line.get_color(), label=cond)
        axes[0].set_xlabel("mean round-trip delay d [s]")
        axes[0].set_ylabel("median completion time [s]")
        axes[0].legend()
        axes[1].set_xlabel("mean round-trip delay d [s]")
        axes[1].set_ylabel("sub-movements per measured trial")
        fig.suptitle("Move-and-wait: completion time and sub-movements against delay")
        save(fig, d, "delays.png")


def sensitivity(d, plots):
    base_dir = os.path.join(d, "baseline")
    if not os.path.isdir(base_dir):
        fail(d, "no baseline/ (run `skinaid experiment sensitivity --param ...`)")
    ref, base = changes(os.path.join(base_dir, "summary.json"))
    runs, skipped = [], []
    for rd in sorted(glob.glob(os.path.join(d, "*@*"))):
        if os.path.exists(os.path.join(rd, "skipped.json")):
            sk = load_json(os.path.join(rd, "skipped.json"))
            if not isinstance(sk, dict) or not isinstance(sk.get("scale"), dict):
                fail(os.path.join(rd, "skipped.json"), "expected scale and reason")
            skipped.append((os.path.basename(rd), str(sk.get("reason", ""))))
            continue
        sw = load_json(os.path.join(rd, "sweep.json"))
        scale = sw.get("scale") if isinstance(sw, dict) else None
        if not isinstance(scale, dict) or len(scale) != 1:
            fail(os.path.join(rd, "sweep.json"), "expected one scaled parameter")
        (param, factor), = scale.items()
        _, ch = changes(os.path.join(rd, "summary.json"))
        runs.append((param, float(factor), ch))
    if not runs:
        fail(d, "no <param>@<factor>/ runs next to baseline/")
    rows = []
    for cond, (t, c, _, _) in base.items():
        rows.append({"parameter": "baseline", "factor": 1.0, "condition": cond,
                     "time_change": t, "collision_change": c})
    for param, factor, ch in runs:
        for cond, (t, c, _, _) in ch.items():
            rows.append({"parameter": param, "factor": factor, "condition": cond,
                         "time_change": t, "collision_change": c})
    write_csv(d, "sensitivity.csv", rows)
    params = list(dict.fromkeys(p for p, _, _ in runs))
    lines = [f"# Sensitivity (one parameter at a time, reference `{ref}`)", ""]
    for cond, (bt, bc, _, _) in base.items():
        lines += [f"## {cond} vs {ref}", "",
                  f"Baseline: completion time {pct(bt)}, collisions {pct(bc)}.", "",
                  "| parameter | factor | completion time | collisions |", "|---|---|---|---|"]
        span = {}
        for p in params:
            pr = sorted((f, ch[cond]) for q, f, ch in runs if q == p and cond in ch)
            span[p] = max(x[1][0] for x in pr) - min(x[1][0] for x in pr) if pr else 0.0
            for f, (t, c, _, _) in pr:
                lines.append(f"| {p} | {f:g} | {pct(t)} | {pct(c)} |")
        order = sorted(params, key=lambda p: -abs(span[p]) if not math.isnan(span[p]) else 0)
        lines += ["", "Largest spans of the completion-time change: " +
                  ", ".join(f"{p} ({100 * span[p]:.1f} points)" for p in order[:5]), ""]
    if skipped:
        lines += ["## Not run", "",
                  "These factors take the parameter out of its valid range; the tornado plot "
                  "has no bar for them.", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in skipped]
        lines.append("")
    write_md(d, "sensitivity.md", lines)
    if plots:
        plt = pyplot()
        conds = list(base.keys())
        fig, axes = plt.subplots(len(conds), 2, figsize=(11, (0.35 * len(params) + 1.6) * len(conds)),
                                 squeeze=False)
        for row, cond in enumerate(conds):
            for col, (k, title) in enumerate(((0, "median completion time"), (1, "collisions"))):
                ax = axes[row][col]
                b = 100 * base[cond][k]
                spans = []
                for p in params:
                    v = [(f, 100 * ch[cond][k]) for q, f, ch in runs if q == p and cond in ch]
                    below = [x for x in v if x[0] < 1.0]
                    above = [x for x in v if x[0] > 1.0]
                    lo = min(below)[1] if below else float("nan")  # at the smallest factor
                    hi = max(above)[1] if above else float("nan")  # at the largest factor
                    spans.append((p, lo, hi))
                spans.sort(key=lambda s: abs(s[2] - s[1]) if not math.isnan(s[2] - s[1]) else 0)
                for y, (p, lo, hi) in enumerate(spans):
                    if not math.isnan(lo):
                        ax.barh(y + 0.2, lo - b, left=b, height=0.4, color="#377eb8")
                    if not math.isnan(hi):
                        ax.barh(y - 0.2, hi - b, left=b, height=0.4, color="#e41a1c")
                if math.isnan(b) or all(math.isnan(s[1]) and math.isnan(s[2]) for s in spans):
                    ax.text(0.5, 0.5, f"no change defined\n(no collisions under {ref})",
                            transform=ax.transAxes, ha="center", va="center")
                else:
                    ax.axvline(b, color="k", lw=1)
                ax.set_yticks(range(len(spans)), [s[0] for s in spans])
                ax.set_xlabel(f"{cond} vs {ref}: change in {title} [%]")
        fig.suptitle("One parameter at a time: blue = smallest factor, red = largest, "
                     "line = baseline")
        save(fig, d, "sensitivity.png")


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, d, name):
    os.makedirs(os.path.join(d, "plots"), exist_ok=True)
    path = os.path.join(d, "plots", name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main(argv):
    args = [a for a in argv[1:] if a != "--no-plots"]
    if len(args) != 2 or args[0] not in ("seeds", "sensitivity", "delays"):
        print(__doc__, file=sys.stderr)
        return 2
    if not os.path.isdir(args[1]):
        fail(args[1], "not a directory")
    {"seeds": seeds, "sensitivity": sensitivity, "delays": delays}[args[0]](
        args[1], "--no-plots" not in argv)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
