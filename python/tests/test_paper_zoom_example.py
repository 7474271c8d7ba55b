"""examples/paper_zoom.py draws a figure a reader can use: one unit per axis (the translations
are not flattened by the rotations' scale), every event line labelled, the legends outside the
data. Checked on the figure the script draws, not on the PNG."""

import importlib.util

import matplotlib

matplotlib.use("Agg")

import wvs  # noqa: E402
from conftest import SOURCE_DIR  # noqa: E402

UNIT_OF = {"vx": "m/s", "vy": "m/s", "vz": "m/s", "wx": "rad/s", "wy": "rad/s", "wz": "rad/s"}


def load_example():
    spec = importlib.util.spec_from_file_location("paper_zoom", SOURCE_DIR / "examples" / "paper_zoom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # defines, runs nothing (main() only as a script)
    return module


def units_on(ax):
    return {UNIT_OF[line.get_label()] for line in ax.get_lines() if line.get_label() in UNIT_OF}


def test_each_axis_carries_one_unit_named_in_its_label_and_events_are_labelled():
    example = load_example()
    result = wvs.simulate(SOURCE_DIR / "scenarios" / "paper-zoom.yaml", laws=example.LAWS)
    figure = example.velocity_figure(result)
    axes = [ax for ax in figure.axes if ax.get_lines()]
    assert len(axes) == 2 * len(example.LAWS)
    for ax in axes:
        units = units_on(ax)
        assert len(units) == 1, f"{ax.get_title()}: {units} on one axis"
    for ax in figure.axes:  # the y label (first column) names the unit of its row
        if ax.get_ylabel():
            assert f"({units_on(ax).pop()})" in ax.get_ylabel()
    events = sum(len(result.runs[law].events) for law in example.LAWS)
    labels = [t.get_text() for ax in figure.axes for t in ax.texts]
    assert events > 0 and len(labels) == events and all(t.startswith("P") for t in labels)
    for ax in figure.axes:  # a legend, if any, lies right of its axes (outside the data)
        if ax.get_legend():
            assert ax.get_legend().get_bbox_to_anchor().x0 >= ax.get_window_extent().x1 - 1
    # Negative control: the check sees two units on one axis.
    import matplotlib.pyplot as plt
    _, mixed = plt.subplots()
    mixed.plot([0, 1], [0, 1], label="vx")
    mixed.plot([0, 1], [0, 1], label="wz")
    assert len(units_on(mixed)) == 2
