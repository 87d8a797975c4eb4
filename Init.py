# GenCone: App-side start-up. Nothing to register before the GUI: the document objects load
# from their module path (GenCone.objects.cone) when a file is opened, headless or not.
