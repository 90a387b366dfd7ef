"""The examples in examples/python run and write their PNGs."""
import os
import subprocess
import sys

import pytest

EXAMPLES = os.path.join(os.environ.get("OMPL_MAV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                        "examples", "python")


@pytest.mark.parametrize("script,args", [
    ("plan_and_plot.py", ["--time", "0.5"]),
    ("fly_and_plot.py", ["--seed", "1", "--goal", "-9", "0.5", "1"]),  # a short flight
])
def test_example_writes_its_png(tmp_path, script, args):
    output = tmp_path / (script[:-3] + ".png")
    run = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args, "--output", str(output)],
                         capture_output=True, text=True, timeout=240, env=os.environ.copy())
    assert run.returncode == 0, run.stderr
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"picture: {output}" in run.stdout
