#!/usr/bin/env python3
"""The arena's per-law table (docs/arena.md, "The table") from one recorded run's files.

    scripts/arena_summary.py --sim SIM_DIR [SIM_DIR ...]
                             --sweep SCENARIO SEED SWEEP_DIR [SWEEP_DIR ...] [--sweep ...]
                             [--bench arena_benchmark.json]

--sim: the folders of `wvs simulate` (metrics.json), one per scenario, in the table's column order.
--sweep: the folders of `wvs verify --sweep` of one scenario and seed (several folders when the laws
were run apart: a sample index is the same variant whatever the laws), as scripts/arena_table.py reads
them. --bench: Google Benchmark's JSON of benches/arena_benchmark (its BM_law rows, labelled with the
law, median of the repetitions if there are several).

Per law: the continuity ratio dt : dt/10 and peak deviation on each scenario, the stable fraction
of each sweep, the runs in which a point left and those that lost every point, the amplitude bins
below the better of ibvs and ibvs-graceful (issue 26's goal: continuous, ratio >= 5 on every
scenario, and no bin below in any sweep), and the microseconds per iteration at n = 8 and 64.
"""

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from arena_table import Sweeps  # noqa: E402

CONTINUOUS = 5.0  # issue 26: a ratio dt : dt/10 of at least 5 on every scenario
# The order of `wvs verify --help`'s law list; a law not in it comes last.
LAW_ORDER = ["ibvs", "weighted-ibvs", "invariant", "weighted-invariant", "ibvs-graceful", "weighted-ibvs-graceful",
             "weighted-ibvs-continuous", "invariant-graceful", "weighted-invariant-graceful",
             "weighted-invariant-continuous", "qp-visibility", "weighted-qp-visibility", "mpc-visibility",
             "weighted-mpc-visibility"]


def read_sims(folders):
    sims = []
    for folder in folders:
        metrics = json.loads((pathlib.Path(folder) / "metrics.json").read_text())
        sims.append((metrics["scenario"], metrics["laws"]))
    return sims


def read_bench(path):
    """{(law, n): microseconds} from BM_law rows (the median aggregate if present)."""
    if path is None:
        return {}
    rows = json.loads(pathlib.Path(path).read_text())["benchmarks"]
    runs = {}
    for row in rows:
        if not row["name"].startswith("BM_law/") or row.get("aggregate_name") not in (None, "median"):
            continue
        n = int(row["run_name"].split("/")[2] if "run_name" in row else row["name"].split("/")[2])
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[row["time_unit"]]
        runs.setdefault((row["label"], n), []).append((row.get("aggregate_name"), row["cpu_time"] * scale))
    out = {}
    for key, values in runs.items():
        medians = [v for a, v in values if a == "median"]
        out[key] = medians[0] if medians else sorted(v for _, v in values)[len(values) // 2]
    return out


def fmt_us(us):
    return "" if us is None else (f"{us:.2f}" if us < 10 else f"{us:.0f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim", nargs="+", required=True)
    parser.add_argument("--sweep", nargs="+", action="append", default=[], metavar="SCENARIO SEED DIR")
    parser.add_argument("--bench", default=None)
    args = parser.parse_args()

    sims = read_sims(args.sim)
    sweeps = []
    for spec in args.sweep:
        if len(spec) < 3:
            sys.exit("--sweep needs SCENARIO SEED and at least one folder")
        sweeps.append((spec[0], spec[1], Sweeps(spec[2:])))
    bench = read_bench(args.bench)
    laws = list(sims[0][1])
    for _, _, sw in sweeps:
        laws += [law for law in sw.laws if law not in laws]
    laws.sort(key=lambda law: LAW_ORDER.index(law) if law in LAW_ORDER else len(LAW_ORDER))
    seeds = sorted({seed for _, seed, _ in sweeps})
    scenarios = [name for name, _ in sims]

    def by_seed(seed, cell):
        return " / ".join(cell(sw) for scenario in scenarios for name, s, sw in sweeps
                          if s == seed and name == scenario) or "not run"

    head = ["law", "ratio dt : dt/10 (" + " / ".join(scenarios) + ")", "peak deviation, mm and rad"]
    head += [f"stable %, seed {s}" for s in seeds]
    head += [f"a point left, % (seed {seeds[0]})", f"all points lost, runs (seed {seeds[0]})"]
    head += [f"bins below the reference, seed {s}" for s in seeds]
    head += ["goal", "us per iteration, n = 8 / 64"]
    print("| " + " | ".join(head) + " |")
    print("|---" * len(head) + "|")
    for law in laws:
        ratios = [m[law]["ratio"] if law in m else None for _, m in sims]
        ratio_cell = " / ".join("not run" if r is None else f"{r:.2f}" for r in ratios)
        peak_cell = " / ".join(
            f"{1e3 * m[law]['peak_position_deviation']:.1f}, {m[law]['peak_orientation_deviation']:.3f}"
            if law in m else "not run" for _, m in sims)
        cells = [f"`{law}`", ratio_cell, peak_cell]

        def ran(sw):
            return law in sw.laws

        for seed in seeds:
            cells.append(by_seed(seed, lambda sw: f"{sw.percent(law, sw.samples, 0):.1f}" if ran(sw) else "-"))
        cells.append(by_seed(seeds[0], lambda sw: f"{sw.percent(law, sw.samples, 1):.1f}" if ran(sw) else "-"))
        cells.append(by_seed(seeds[0], lambda sw: f"{sw.lost(law)}" if ran(sw) else "-"))
        goal_possible = all(r is not None and r >= CONTINUOUS for r in ratios)
        complete = True
        for seed in seeds:
            parts = []
            for scenario in scenarios:
                found = [sw for name, s, sw in sweeps if s == seed and name == scenario]
                below = found[0].below_reference(law) if found and ran(found[0]) else None
                if below is None:
                    parts.append("-")
                    complete = False
                elif not below:
                    parts.append("none")
                else:
                    goal_possible = False
                    parts.append(f"{len(below)} (worst {min(d for _, d in below):+.1f})")
            cells.append(" / ".join(parts))
        continuous = all(r is not None and r >= CONTINUOUS for r in ratios)
        cells.append("**met**" if goal_possible and complete else
                     ("not measured" if goal_possible else ("not met" if continuous else "not met (not continuous)")))
        cells.append(f"{fmt_us(bench.get((law, 8)))} / {fmt_us(bench.get((law, 64)))}" if bench else "")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
