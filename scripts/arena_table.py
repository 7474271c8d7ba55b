#!/usr/bin/env python3
"""The arena's sweep tables (docs/arena.md) from the files of `wvs verify --sweep`.

    scripts/arena_table.py SWEEP_DIR [SWEEP_DIR ...] [--first K] [--bins 6] [--max-amplitude 3]

Reads sweep.csv of each folder (the same scenario and seed: a sample index is the same variant in
every sweep of that seed, whatever --samples, as each is drawn from its own generator seeded with
(seed, index)), keeps the samples below K if given (to set a law run on the first K variants only
beside the others), and prints in markdown, per amplitude bin: the stable fraction of each law, the
fraction of its runs in which a point left the image, and the bins where a law is below the better
of ibvs and ibvs-graceful (the goal of issue 26), with the difference in points.
"""

import argparse
import csv
import pathlib
import sys

REFERENCE = ("ibvs", "ibvs-graceful")


def read(folder, first):
    rows = []
    with open(pathlib.Path(folder) / "sweep.csv", newline="") as f:
        for row in csv.DictReader(f):
            if first is None or int(row["sample"]) < first:
                rows.append(row)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--first", type=int, default=None, help="only the samples below this index")
    parser.add_argument("--bins", type=int, default=6)
    parser.add_argument("--max-amplitude", type=float, default=3.0)
    args = parser.parse_args()

    laws, outcome, amplitude = [], {}, {}
    for folder in args.folders:
        for row in read(folder, args.first):
            law, sample = row["law"], int(row["sample"])
            if law not in laws:
                laws.append(law)
            a = float(row["amplitude"])
            if amplitude.setdefault(sample, a) != a:
                sys.exit(f"{folder}: sample {sample} has amplitude {a}, another folder {amplitude[sample]}: not the same sweep")
            outcome[(law, sample)] = (row["failure"] == "stable", row["point_left"] == "1", row["failure"])
    samples = sorted(amplitude)
    for law in laws:
        missing = [s for s in samples if (law, s) not in outcome]
        if missing:
            sys.exit(f"{law}: no outcome for samples {missing[:5]}...: pass --first to compare on common samples")

    def bin_of(a):
        return min(max(int(a / args.max_amplitude * args.bins), 0), args.bins - 1)

    bins = [[s for s in samples if bin_of(amplitude[s]) == b] for b in range(args.bins)]
    width = args.max_amplitude / args.bins

    def percent(law, group, field):
        return 100.0 * sum(outcome[(law, s)][field] for s in group) / len(group) if group else float("nan")

    for title, field in (("stable (%)", 0), ("a point left the image (% of runs)", 1)):
        print(f"| {title}: amplitude | " + " | ".join(laws) + " |")
        print("|---|" + "---:|" * len(laws))
        for b, group in enumerate(bins):
            cells = " | ".join(f"{percent(law, group, field):.1f}" for law in laws)
            print(f"| {b * width:.1f}-{(b + 1) * width:.1f} (n = {len(group)}) | {cells} |")
        print("| overall | " + " | ".join(f"{percent(law, samples, field):.1f}" for law in laws) + " |\n")

    lost = {law: sum(outcome[(law, s)][2] == "all-points-lost" for s in samples) for law in laws}
    print("all points lost (runs): " + ", ".join(f"{law} {n}" for law, n in lost.items()) + "\n")
    if all(r in laws for r in REFERENCE):
        below = {}
        for law in laws:
            for b, group in enumerate(bins):
                best = max(percent(r, group, 0) for r in REFERENCE)
                mine = percent(law, group, 0)
                if group and mine < best - 1e-9:
                    below.setdefault(law, []).append(f"{b * width:.1f}-{(b + 1) * width:.1f} ({mine - best:+.1f})")
        print("bins below max(ibvs, ibvs-graceful): " +
              ("; ".join(f"{law}: {', '.join(v)}" for law, v in below.items()) if below else "none") + "\n")


if __name__ == "__main__":
    main()
