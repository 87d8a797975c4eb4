"""Build every example in examples/ headless: out/<name>.FCStd and out/<name>.step.

Run with FreeCAD's Python: /usr/bin/python3 scripts/build_examples.py [out_dir]
Prints one line per example (volume, validity, samples, error bound, build time).
"""

import glob
import importlib
import json
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "examples"))
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(lib) and lib not in sys.path:
        sys.path.append(lib)

import FreeCAD  # noqa: E402
import Import  # noqa: E402


def example_names():
    return sorted(os.path.splitext(os.path.basename(p))[0]
                  for p in glob.glob(os.path.join(ROOT, "examples", "*.py")) if not os.path.basename(p).startswith("_"))


def build(name, out):
    module = importlib.import_module(name)
    doc = FreeCAD.newDocument(name)
    start = time.perf_counter()
    cone = module.build(doc)
    seconds = time.perf_counter() - start
    shape = cone.Shape
    fcstd = os.path.join(out, name + ".FCStd")
    step = os.path.join(out, name + ".step")
    doc.saveAs(fcstd)
    Import.export([cone], step)
    info = {
        "name": name,
        "title": getattr(module, "TITLE", name),
        "shape": shape.ShapeType,
        "valid": shape.isValid(),
        "volume": shape.Volume,
        "faces": len(shape.Faces),
        "samples": getattr(cone, "Samples", None),  # (a BranchedCone has none of its own)
        "error_bound_mm": cone.ErrorBound.Value if hasattr(cone, "ErrorBound") else float("nan"),
        "seconds": round(seconds, 3),
        "fcstd": fcstd,
        "step": step,
    }
    FreeCAD.closeDocument(doc.Name)
    return info


def main():
    out = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "out"))
    os.makedirs(out, exist_ok=True)
    results = []
    for name in example_names():
        info = build(name, out)
        results.append(info)
        bound = info["error_bound_mm"]  # NaN for objects without an ErrorBound (a junction)
        print("%-16s %-5s valid=%s volume=%.1f mm3 faces=%d samples=%s error<=%s  %.2fs"
              % (name, info["shape"], info["valid"], info["volume"], info["faces"],
                 "-" if info["samples"] is None else info["samples"],
                 "%.2g mm" % bound if bound == bound else "(no bound)", info["seconds"]))
    with open(os.path.join(out, "examples.json"), "w") as f:
        json.dump(results, f, indent=1)
    bad = [r["name"] for r in results if not (r["valid"] and r["shape"] == "Solid")]
    if bad:
        print("examples that did not give a valid solid: %s" % ", ".join(bad))
        sys.exit(1)


if __name__ == "__main__":
    main()
