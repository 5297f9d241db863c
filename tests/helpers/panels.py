"""A panel's draw() run headlessly (there is no window): the labels it shows."""

from __future__ import annotations

from types import SimpleNamespace


class LabelRecorder:
    """Stands in for a panel's UILayout (there is no window headless): every sub-layout is itself,
    and label texts are kept."""

    def __init__(self) -> None:
        self.labels: list[str] = []

    def label(self, text="", **_kwargs):
        self.labels.append(text)

    def __getattr__(self, _name):
        return lambda *args, **kwargs: self


def drawn_labels(panel, scene=None) -> list[str]:
    layout = LabelRecorder()
    view_layer = scene.view_layers[0] if scene is not None else None
    panel.draw(SimpleNamespace(layout=layout), SimpleNamespace(scene=scene, view_layer=view_layer))
    return layout.labels
