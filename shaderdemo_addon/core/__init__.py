"""The base every layer may use: GLSL source files and the constants Python shares with them, the
compile-log parser, the cache lifetime rule, the Blender-version table. Nothing here reads a scene or
draws."""
