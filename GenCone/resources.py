"""Where GenCone's icons and .ui files are (Resources/ beside the GenCone package)."""

import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICONS = os.path.join(ROOT, "Resources", "icons")
UI = os.path.join(ROOT, "Resources", "ui")


def icon(name):
    return os.path.join(ICONS, name + ".svg")


def ui(name):
    return os.path.join(UI, name + ".ui")
