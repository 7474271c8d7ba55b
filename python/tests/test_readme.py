"""The README's Python section runs as printed, with the results its comments give; so does the
example it names."""

import contextlib
import io
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def readme_python_section():
    text = (SOURCE_DIR / "README.md").read_text()
    start = text.index("## Python: `import wvs`")
    return text[start:text.index("\n## ", start + 1)]


def test_the_readme_python_example_runs_as_printed(monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", readme_python_section(), re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(SOURCE_DIR)  # the README runs from the repository's root; it writes nothing
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(blocks[0], "README.md", "exec"), {})
    lines = printed.getvalue().splitlines()
    assert lines[0].endswith(" 3"), lines[0]
    assert lines[1].startswith("10.02")
    assert lines[2] == "(1001, 6)"
    assert lines[3].startswith("2.646")
    assert lines[4] == "points[2].Z | points[2].Z: expected a finite depth > 0, got -1"


def test_the_readme_example_script_draws_the_velocity_figure(tmp_path):
    command = re.search(r"PYTHONPATH=build/python /usr/bin/python3 (examples/\S+\.py)", readme_python_section())
    script = SOURCE_DIR / command.group(1)
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                         env=dict(os.environ, MPLBACKEND="Agg"))
    assert out.returncode == 0, out.stderr
    figure = tmp_path / "paper-zoom-velocity.png"
    assert figure.stat().st_size > 10_000
    assert "weighted-invariant ratio 10.02" in out.stdout  # README: 10.02 on paper-zoom
