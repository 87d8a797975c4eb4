# GenCone workbench: registered with FreeCAD's GUI. Kept thin: the work is in the GenCone package.


class GenConeWorkbench(Workbench):  # noqa: F821 (FreeCAD provides Workbench to InitGui.py)
    MenuText = "GenCone"
    ToolTip = "Generalized cones: sections swept along trajectories under profile and twist laws"

    def __init__(self):
        from GenCone import resources

        self.__class__.Icon = resources.icon("GenCone")

    def Initialize(self):
        from GenCone.gui import commands

        self.appendToolbar("GenCone", commands.COMMANDS)
        self.appendMenu("GenCone", commands.COMMANDS)

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(GenConeWorkbench())  # noqa: F821


def _add_preferences():
    """Edit > Preferences > GenCone: the defaults of new cones and the live preview."""
    from GenCone import resources

    Gui.addIconPath(resources.ICONS)  # noqa: F821  (the page's icon: preferences-gencone.svg)
    Gui.addPreferencePage(resources.ui("Preferences"), "GenCone")  # noqa: F821


_add_preferences()
