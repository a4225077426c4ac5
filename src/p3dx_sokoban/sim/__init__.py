"""The built-in P3-DX simulator: world physics and ARCOS robots (pure), and its server."""
