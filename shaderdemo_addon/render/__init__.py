"""The one render path, above the effects: the renderer (snapshot -> plan -> frame graph -> passes ->
target), the frame plan, and the list of every shader variant."""
