#!/usr/bin/env python3
"""Runs scenarios/paper-zoom.yaml from Python and draws the velocity figure (the paper's Fig. 2a-b
against Fig. 4a-b): the twist of the unweighted and the weighted invariant laws, the times a point
leaves or enters the image marked.

    PYTHONPATH=build/python /usr/bin/python3 examples/paper_zoom.py [OUT.png]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import wvs  # noqa: E402

scenario = pathlib.Path(__file__).resolve().parents[1] / "scenarios" / "paper-zoom.yaml"
out = sys.argv[1] if len(sys.argv) > 1 else "paper-zoom-velocity.png"

result = wvs.simulate(scenario, laws=["invariant", "weighted-invariant"])
figure, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 6.2))
for ax, law in zip(axes, ["invariant", "weighted-invariant"]):
    trajectory, run = result.trajectories[law], result.runs[law]
    for j, name in enumerate(["vx", "vy", "vz", "wx", "wy", "wz"]):
        ax.plot(trajectory.t, trajectory.v_c[:, j], label=name, linestyle="-" if j < 3 else "--")
    for event in run.events:
        ax.axvline(event.t, color="grey", linewidth=0.8, linestyle=":")
    ratio = result.metrics["laws"][law]["ratio"]
    ax.set_title(f"{law}: continuity ratio {ratio:.2f} (about 10: continuous, about 1: jumps)")
    ax.set_ylabel("m/s, rad/s")
    ax.grid(True, linewidth=0.3)
axes[0].legend(ncol=6, fontsize="small")
axes[-1].set_xlabel("t (s)")
figure.tight_layout()
figure.savefig(out, dpi=100)
print(f"{out}: invariant ratio {result.metrics['laws']['invariant']['ratio']:.2f}, "
      f"weighted-invariant ratio {result.metrics['laws']['weighted-invariant']['ratio']:.2f}")
