"""scripts/build_examples.py, the headless half of the README's demo (bash scripts/demo.sh), as a
new user runs it: every example in examples/ builds a valid solid, its FCStd and STEP written."""

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_build_examples_builds_every_example(tmp_path):
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "build_examples.py"), str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    results = json.load(open(os.path.join(str(tmp_path), "examples.json")))
    names = sorted(os.path.splitext(f)[0] for f in os.listdir(os.path.join(ROOT, "examples"))
                   if f.endswith(".py") and not f.startswith("_"))
    assert sorted(r["name"] for r in results) == names
    for r in results:
        assert r["valid"] and r["shape"] == "Solid", r["name"]
        assert os.path.getsize(r["fcstd"]) > 0 and os.path.getsize(r["step"]) > 0
