"""The UI's static assets (meshes, logo, Foxglove layout), found with `importlib.resources`
both in a checkout and in an installed copy: `app.scene.assets` reads them."""
