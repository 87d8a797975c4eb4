<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>GenCone</name>
  <description>Generalized cones: a section swept along a trajectory under sweep rules (a profile law that scales it, even back and forth along the path, and a twist law), built as exact-to-tolerance C2 B-spline solids that recompute from their sketches.</description>
  <version>0.1.0</version>
  <date>2026-12-13</date>
  <maintainer email="gencone@users.noreply.github.com">GenCone developers</maintainer>
  <license file="LICENSE">LGPL-2.1-or-later</license>
  <url type="repository" branch="main">https://github.com/gencone/GenCone</url>
  <url type="readme">https://github.com/gencone/GenCone/blob/main/README.md</url>
  <icon>Resources/icons/GenCone.svg</icon>
  <freecadmin>0.20.0</freecadmin>
  <depend type="python">numpy</depend>
  <tag>sweep</tag>
  <tag>generalized cone</tag>
  <tag>B-spline</tag>
  <content>
    <workbench>
      <name>GenCone</name>
      <classname>GenConeWorkbench</classname>
      <icon>Resources/icons/GenCone.svg</icon>
      <subdirectory>./</subdirectory>
      <freecadmin>0.20.0</freecadmin>
    </workbench>
  </content>
</package>
