"""Render a GenCone tube with zebra stripes, inside the FreeCAD GUI (under Xvfb).

Run as:  QTWEBENGINE_DISABLE_SANDBOX=1 xvfb-run -a -s "-screen 0 1280x900x24" freecad scripts/render_zebra.py
GENCONE_ZEBRA names the picture (default docs/images/zebra_tube.png in this checkout).

The tube is along bench_tube's spine (the 3D B-spline through 8 points), a circle r = 5 mm
(bench_tube's 2 mm would leave the stripes too thin to see; GENCONE_ZEBRA_R changes it), Frenet
frame, GenCone's default Tolerance and AngularTolerance. It is several B-spline faces, whose
boundaries are drawn thin in red; the
stripes are a reflection of a striped environment (a sphere map: a black-and-white band texture,
``SoTexture2``, addressed by ``SoTextureCoordinateEnvironment``, put above the shape in the
object's scene graph, as the Curves workbench's ZebraTool does). A stripe follows the surface's
normals, so it runs on unbroken across a seam where the faces are tangent (G1) and breaks where
they are not. Works with FreeCAD 0.20 and 1.x (``from pivy import coin``, the ``PySide`` shim).
Leaves with os._exit: 0 when the picture was written.
"""

import math
import os
import sys
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui
from pivy import coin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.environ.get("GENCONE_ZEBRA", os.path.join(ROOT, "docs", "images", "zebra_tube.png"))
SIZE = (800, 600)  # like the other gallery pictures
RADIUS = float(os.environ.get("GENCONE_ZEBRA_R", 5.0))
STRIPES = int(os.environ.get("GENCONE_ZEBRA_STRIPES", 6))  # black-and-white pairs across the texture
TEXTURE = 256  # texels a side

# this checkout's GenCone, not one installed in the user's Mod folder
while ROOT in sys.path:
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)


def spine_edge():
    """bench_tube's B-spline spine: 8 points of (R(t) cos t, R(t) sin t, 4t), R = 20 + 5 sin 0.8t."""
    import Part

    pts = []
    for i in range(8):
        t = i / 7.0 * 2.0 * math.pi * 1.25
        rad = 20.0 + 5.0 * math.sin(0.8 * t)
        pts.append(App.Vector(rad * math.cos(t), rad * math.sin(t), 4.0 * t))
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def stripe_nodes():
    """The texture (vertical black and white bands), a scale of it and the sphere-map coordinates."""
    band = TEXTURE // (2 * STRIPES)
    row = bytes(255 if (i // band) % 2 == 0 else 0 for i in range(TEXTURE))
    texture = coin.SoTexture2()
    texture.image.setValue(coin.SbVec2s(TEXTURE, TEXTURE), 1, row * TEXTURE)
    texture.model = coin.SoTexture2.MODULATE  # keeps the shading under the stripes
    texture.wrapS = texture.wrapT = coin.SoTexture2.REPEAT
    scale = coin.SoTexture2Transform()
    scale.scaleFactor.setValue(1.0, 1.0)
    return [texture, scale, coin.SoTextureCoordinateEnvironment()]


def faces_node(root):
    """(group, index): where the stripes go, just before the shape's face set in its own group,
    so that the faces' boundaries (drawn after, in another group) keep their colour; the object's
    root node (stripes on everything) if no face set is found."""
    search = coin.SoSearchAction()
    search.setType(coin.SoIndexedFaceSet.getClassTypeId(), True)  # PartGui's SoBrepFaceSet derives from it
    search.setInterest(coin.SoSearchAction.FIRST)
    search.setSearchingAll(True)  # the display modes are children of a switch
    search.apply(root)
    path = search.getPath()
    if path is not None and path.getLength() >= 2:
        group = path.getNodeFromTail(1)
        faceset = path.getTail()
        if group.isOfType(coin.SoGroup.getClassTypeId()):
            return group, group.findChild(faceset)
    return root, 1


def render():
    status = 1
    try:
        import Part
        import GenCone

        doc = App.newDocument("ZebraTube")
        spine = doc.addObject("Part::Feature", "Spine")
        spine.Shape = spine_edge()
        circle = doc.addObject("Part::Feature", "Circle")
        circle.Shape = Part.Wire(Part.makeCircle(RADIUS))
        cone = GenCone.make_cone(spine, circle, frame="Frenet", doc=doc)
        faces = [f for f in cone.Shape.Faces if not isinstance(f.Surface, Part.Plane)]
        print("zebra: the tube has %d lateral faces" % len(faces))

        for obj in doc.Objects:
            if obj.ViewObject is not None:
                obj.ViewObject.Visibility = obj is cone
        vobj = cone.ViewObject
        vobj.ShapeColor = (1.0, 1.0, 1.0)
        vobj.DisplayMode = "Flat Lines"  # the faces' boundaries drawn thin in red, the stripes crossing them
        vobj.LineColor = (0.85, 0.1, 0.1)
        vobj.LineWidth = 2.0
        vobj.Deviation = 0.02  # a fine mesh: the stripes are interpolated across its triangles
        vobj.AngularDeflection = 4.0
        doc.recompute()
        QtGui.QApplication.processEvents()

        group, at = faces_node(vobj.RootNode)
        for k, node in enumerate(stripe_nodes()):
            group.insertChild(node, at + k)

        view = Gui.getDocument(doc.Name).ActiveView
        view.setAxisCross(False) if hasattr(view, "setAxisCross") else None
        view.viewIsometric()
        view.fitAll()
        camera = view.getCameraNode()
        if hasattr(camera, "height"):
            camera.height.setValue(camera.height.getValue() * float(os.environ.get("GENCONE_ZEBRA_ZOOM", 0.8)))
        QtGui.QApplication.processEvents()
        os.makedirs(os.path.dirname(OUT), exist_ok=True)
        view.saveImage(OUT, SIZE[0], SIZE[1], "White")
        print("zebra: rendered %s" % OUT)
        status = 0
    except Exception:
        traceback.print_exc()
    sys.stdout.flush()
    os._exit(status)


QtCore.QTimer.singleShot(500, render)
