"""Start a driver script inside the real FreeCAD GUI under Xvfb and read what it reports."""

import json
import os
import signal
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def run_driver(tmp_path_factory, driver, shot=None, timeout=300):
    """Run ``driver`` (a file beside this one) in FreeCAD with GenCone installed the way users
    install it (a fresh HOME whose Mod folder links this checkout); return its JSON report,
    with "_shot" the screenshot path and "_shots" the folder for the README's pictures."""
    tmp = tmp_path_factory.mktemp(os.path.splitext(driver)[0])
    home = tmp / "home"
    mod = home / ".local" / "share" / "FreeCAD" / "Mod"
    mod.mkdir(parents=True)
    (mod / "GenCone").symlink_to(ROOT)
    out = tmp / "gui.json"
    shot = shot or str(tmp / "gui.png")
    shots = os.environ.get("GENCONE_GUI_SHOTS", str(tmp))
    env = dict(os.environ, HOME=str(home), GENCONE_GUI_OUT=str(out), GENCONE_GUI_SHOT=shot, GENCONE_GUI_SHOTS=shots,
               QTWEBENGINE_DISABLE_SANDBOX="1", XDG_RUNTIME_DIR=str(tmp), GENCONE_GUI_DIR=HERE)
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x900x24", "freecad", os.path.join(HERE, driver)]
    # its own process group, so a hang ends what this test started and nothing else (xvfb-run
    # does not pass a kill on to FreeCAD)
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
        log = stdout[-3000:] + stderr[-3000:]
    except subprocess.TimeoutExpired as err:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        log = "timed out after %s s" % err.timeout
    partial = str(out) + ".partial"
    last = json.loads(open(partial).read())["steps"][-1:] if os.path.exists(partial) else []
    assert out.exists(), "the GUI driver %s did not finish (last step: %s):\n%s" % (driver, last, log)
    result = json.loads(out.read_text())
    result["_shot"] = shot
    result["_shots"] = shots
    result["_log"] = log
    return result
