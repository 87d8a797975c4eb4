"""GenCone's geometry kernel: pure numpy, never imports FreeCAD, Part or PySide."""
