"""GenCone's preferences (Edit > Preferences > GenCone): the defaults of new cones made in the
GUI and the task panel's live preview. Stored in FreeCAD's parameters under
``User parameter:BaseApp/Preferences/Mod/GenCone`` by the page's Gui::Pref* widgets
(Resources/ui/Preferences.ui); the macro API keeps its documented defaults."""

import FreeCAD

PATH = "User parameter:BaseApp/Preferences/Mod/GenCone"
#: the frame modes in the order of the page's combo box (PrefComboBox stores the index)
FRAME_CHOICES = ("Frenet", "RotationMinimizing", "Fixed", "UpVector")


def group():
    return FreeCAD.ParamGet(PATH)


def tolerance():
    """Default Tolerance of new cones (mm)."""
    value = group().GetFloat("Tolerance", 0.001)
    return value if value > 0 else 0.001


def angular_tolerance():
    """Default AngularTolerance of new cones (rad)."""
    value = group().GetFloat("AngularTolerance", 1e-4)
    return value if value > 0 else 1e-4


def frame_mode():
    index = group().GetInt("FrameMode", 0)
    return FRAME_CHOICES[index] if 0 <= index < len(FRAME_CHOICES) else FRAME_CHOICES[0]


def live_preview():
    return group().GetBool("LivePreview", True)
