#!/usr/bin/env python3
"""The arena's sweep tables (docs/arena.md) from the files of `wvs verify --sweep`.

    scripts/arena_table.py SWEEP_DIR [SWEEP_DIR ...] [--first K] [--bins 6] [--max-amplitude 3] [--rows]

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


class Sweeps:
    """The outcomes of one scenario and seed, from one or more sweep folders (each law once)."""

    def __init__(self, folders, first=None, bins=6, max_amplitude=3.0):
        self.laws, self.outcome, self.amplitude = [], {}, {}
        for folder in folders:
            for row in read(folder, first):
                law, sample = row["law"], int(row["sample"])
                if law not in self.laws:
                    self.laws.append(law)
                a = float(row["amplitude"])
                if self.amplitude.setdefault(sample, a) != a:
                    sys.exit(f"{folder}: sample {sample} has amplitude {a}, another folder {self.amplitude[sample]}: "
                             "not the same sweep")
                self.outcome[(law, sample)] = (row["failure"] == "stable", row["point_left"] == "1", row["failure"])
        self.samples = sorted(self.amplitude)
        for law in self.laws:
            missing = [s for s in self.samples if (law, s) not in self.outcome]
            if missing:
                sys.exit(f"{law}: no outcome for samples {missing[:5]}...: pass --first to compare on common samples")
        self.width = max_amplitude / bins

        def bin_of(a):
            return min(max(int(a / max_amplitude * bins), 0), bins - 1)

        self.bins = [[s for s in self.samples if bin_of(self.amplitude[s]) == b] for b in range(bins)]

    def bin_name(self, b):
        return f"{b * self.width:.1f}-{(b + 1) * self.width:.1f}"

    def percent(self, law, group, field):
        """Stable (field 0) or point-left (field 1) percentage of `law` over the samples `group`."""
        return 100.0 * sum(self.outcome[(law, s)][field] for s in group) / len(group) if group else float("nan")

    def lost(self, law):
        """Runs of `law` that lost every point."""
        return sum(self.outcome[(law, s)][2] == "all-points-lost" for s in self.samples)

    def below_reference(self, law):
        """[(bin name, difference in points)] where `law` is below the better of ibvs and ibvs-graceful
        (issue 26's goal), or None when a reference law is not in these sweeps."""
        if not all(r in self.laws for r in REFERENCE):
            return None
        below = []
        for b, group in enumerate(self.bins):
            best = max(self.percent(r, group, 0) for r in REFERENCE)
            mine = self.percent(law, group, 0)
            if group and mine < best - 1e-9:
                below.append((self.bin_name(b), mine - best))
        return below


def print_rows(sw):
    head = [f"{sw.bin_name(b)} (n = {len(g)})" for b, g in enumerate(sw.bins)]
    print("| law | " + " | ".join(head) + " | overall | a point left (%) | all points lost (runs) |")
    print("|---|" + "---:|" * (len(head) + 3))
    for law in sw.laws:
        below = dict(sw.below_reference(law) or [])
        cells = []
        for b, group in enumerate(sw.bins):
            cell = f"{sw.percent(law, group, 0):.1f}"
            if sw.bin_name(b) in below:
                cell += f" ({below[sw.bin_name(b)]:+.1f})"
            cells.append(cell)
        cells += [f"{sw.percent(law, sw.samples, 0):.1f}", f"{sw.percent(law, sw.samples, 1):.1f}", str(sw.lost(law))]
        print(f"| {law} | " + " | ".join(cells) + " |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--first", type=int, default=None, help="only the samples below this index")
    parser.add_argument("--bins", type=int, default=6)
    parser.add_argument("--max-amplitude", type=float, default=3.0)
    parser.add_argument("--rows", action="store_true",
                        help="one row per law (docs/arena.md's tables): the stable fraction per bin, with the "
                             "difference to the reference where below, overall, point left, all points lost")
    args = parser.parse_args()
    sw = Sweeps(args.folders, args.first, args.bins, args.max_amplitude)
    laws = sw.laws
    if args.rows:
        print_rows(sw)
        return

    for title, field in (("stable (%)", 0), ("a point left the image (% of runs)", 1)):
        print(f"| {title}: amplitude | " + " | ".join(laws) + " |")
        print("|---|" + "---:|" * len(laws))
        for b, group in enumerate(sw.bins):
            cells = " | ".join(f"{sw.percent(law, group, field):.1f}" for law in laws)
            print(f"| {sw.bin_name(b)} (n = {len(group)}) | {cells} |")
        print("| overall | " + " | ".join(f"{sw.percent(law, sw.samples, field):.1f}" for law in laws) + " |\n")

    print("all points lost (runs): " + ", ".join(f"{law} {sw.lost(law)}" for law in laws) + "\n")
    below = {law: sw.below_reference(law) for law in laws}
    if all(v is not None for v in below.values()):
        below = {law: v for law, v in below.items() if v}
        print("bins below max(ibvs, ibvs-graceful): " +
              ("; ".join(f"{law}: {', '.join(f'{b} ({d:+.1f})' for b, d in v)}" for law, v in below.items())
               if below else "none") + "\n")


if __name__ == "__main__":
    main()
