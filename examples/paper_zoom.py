#!/usr/bin/env python3
"""Runs scenarios/paper-zoom.yaml from Python and draws the velocity figure (the paper's Fig. 2a-b
against Fig. 4a-b): the twist of the unweighted and the weighted invariant laws, translation (m/s)
and rotation (rad/s) on axes of their own, the times a point leaves or enters the image marked and
labelled.

    PYTHONPATH=build/python /usr/bin/python3 examples/paper_zoom.py [OUT.png]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import wvs  # noqa: E402

LAWS = ["invariant", "weighted-invariant"]
# One axis per unit: the translations (m/s) are some 10 times smaller than the rotations (rad/s)
# here and would lie flat on zero on a shared axis.
UNITS = [("translation (m/s)", ["vx", "vy", "vz"], slice(0, 3)),
         ("rotation (rad/s)", ["wx", "wy", "wz"], slice(3, 6))]


def velocity_figure(result):
    """The figure: a column per law, a row per unit (rows share their y axis, so the two laws
    compare at one scale)."""
    figure, axes = plt.subplots(2, len(LAWS), sharex=True, sharey="row", figsize=(12, 6.5), squeeze=False)
    for column, law in enumerate(LAWS):
        trajectory, run = result.trajectories[law], result.runs[law]
        ratio = result.metrics["laws"][law]["ratio"]
        axes[0, column].set_title(f"{law}: continuity ratio {ratio:.2f}\n(about 10: continuous, about 1: jumps)",
                                  fontsize="medium")
        for row, (unit, names, columns) in enumerate(UNITS):
            ax = axes[row, column]
            for name, values in zip(names, trajectory.v_c[:, columns].T):
                ax.plot(trajectory.t, values, label=name)
            for event in run.events:
                colour = "tab:green" if event.entered else "tab:red"
                ax.axvline(event.t, color=colour, linewidth=0.8, linestyle=":")
                if row == 0:
                    ax.annotate(f"P{event.point + 1} {'in' if event.entered else 'out'}", (event.t, 1.0),
                                xycoords=("data", "axes fraction"), xytext=(2, -2), textcoords="offset points",
                                rotation=90, va="top", fontsize="x-small", color=colour)
            if column == 0:
                ax.set_ylabel(unit)
            ax.grid(True, linewidth=0.3)
    for row in range(len(UNITS)):
        axes[row, -1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    figure.tight_layout()
    return figure


def main():
    scenario = pathlib.Path(__file__).resolve().parents[1] / "scenarios" / "paper-zoom.yaml"
    out = sys.argv[1] if len(sys.argv) > 1 else "paper-zoom-velocity.png"
    result = wvs.simulate(scenario, laws=LAWS)
    velocity_figure(result).savefig(out, dpi=100)
    print(f"{out}: invariant ratio {result.metrics['laws']['invariant']['ratio']:.2f}, "
          f"weighted-invariant ratio {result.metrics['laws']['weighted-invariant']['ratio']:.2f}")


if __name__ == "__main__":
    main()
