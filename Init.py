# GenCone: App-side start-up. The document objects load from their module path
# (GenCone.objects.cone) when a file is opened, headless or not; skeleton graph files open
# through GenCone's importer (File > Open, File > Import).

FreeCAD.addImportType("GenCone skeleton graph (*.skel *.skeleton)", "GenCone.importer")  # noqa: F821
