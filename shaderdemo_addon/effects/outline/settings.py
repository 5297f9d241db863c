"""The outline's settings (Object.shaderdemo.outline): the hull or the screen-space pass."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number


MITRE_LIMIT = 1.5  # measured: docs/manual.md, Outline
DEPTH_OFFSET = 4.0


class OutlineObjectSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Outline", update=tag_owner, default=False, description="Draw a coloured outline around this object")
    color: FloatVectorProperty(
        name="Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.02, 0.02, 0.02),
        description="Colour of the outline")
    width: FloatProperty(
        name="Width", update=tag_owner, default=0.03, min=0.0, soft_max=10.0,
        description="Outline width: world units or pixels (1 to 256), as Width Mode says; "
                    "the screen-space method's is always in pixels")
    width_mode: EnumProperty(
        name="Width Mode", update=tag_owner,
        items=(("WORLD", "World", "Width in world units: thinner with distance, like a shell"),
               ("PIXELS", "Pixels", "Width in screen pixels, the same at any distance")),
        default="WORLD", description="What the outline width is measured in")
    mode: EnumProperty(
        name="Method", update=tag_owner,
        items=(("HULL", "Inverted Hull", "The original's hull: vertices pushed out along smoothed normals, "
                                         "front faces culled; one extra draw of the same buffers"),
               ("SCREEN", "Screen Space", "A post pass on depth and normal discontinuities of the frame; "
                                          "also outlines inner creases")),
        default="HULL", description="How the outline is made")
    mitre_limit: FloatProperty(
        name="Mitre Limit", update=tag_owner, default=MITRE_LIMIT, min=1.0, max=16.0,
        description="Inverted hull: most widths a corner moves on screen; sharper corners are cut off "
                    "there (a bevel), like an SVG stroke's miter limit")
    depth_offset: FloatProperty(
        name="Depth Offset", update=tag_owner, default=DEPTH_OFFSET, min=0.0, max=16.0,
        description="Inverted hull: widths the hull is moved back along the view ray, so it does not "
                    "show in front of the surface in concave regions")
    hull_normals: EnumProperty(
        name="Hull Normals", update=tag_owner,
        items=(("MITRE", "Mitred", "Averaged over corners at a position, the silhouette mitred on screen: "
                                   "the width asked on hard edges"),
               ("SMOOTHED", "Smoothed", "One width along the normal averaged over corners at a position "
                                        "(the outline normals bakers make): thinner on hard edges")),
        default="MITRE", description="How the inverted hull pushes its corners")


MIN_WORLD_WIDTH = 1.0e-6  # world units: a width of 0 (or below) is not an outline
MAX_WORLD_WIDTH = 1.0e3
MIN_PIXEL_WIDTH, MAX_PIXEL_WIDTH = 1.0, 256.0  # pixels: the distance field's reach (effects/edge_outline/)
OBJECT_RULES = {"color": number(0.0, MAX_COLOR), "width": number(MIN_WORLD_WIDTH, MAX_WORLD_WIDTH),
                "mitre_limit": number(1.0, 16.0), "depth_offset": number(0.0, 16.0)}


def in_pixels(values) -> bool:
    """Whether an object's outline width is in pixels: the screen-space mode's always is."""
    return values.mode == "SCREEN" or values.width_mode == "PIXELS"


def checked_pixel_width(values, owner: str, report) -> float:
    """The boundary rule of a width in pixels (the field's own rule above cannot know the mode):
    above MAX_PIXEL_WIDTH clamped and reported (a boundary.Report); 0, negative and NaN were
    already (OBJECT_RULES); a finite width under a pixel (a world width left when the mode
    changed, as the 0.03 default) is drawn 1 pixel wide, without a warning."""
    width = float(values.width)
    if width > MAX_PIXEL_WIDTH:
        report.add(f"object '{owner}'", "outline.width (pixels)", width,
                   f"is outside [{MIN_PIXEL_WIDTH:g}, {MAX_PIXEL_WIDTH:g}] pixels", f"{MAX_PIXEL_WIDTH:g} used",
                   MAX_PIXEL_WIDTH)
        return MAX_PIXEL_WIDTH
    return max(width, MIN_PIXEL_WIDTH)


def draw_object(layout, settings, _context) -> None:
    layout.active = settings.enabled
    for name in ("mode", "color", "width"):
        layout.prop(settings, name)
    hull = layout.column()
    hull.active = settings.mode == "HULL"
    hull.row().prop(settings, "width_mode", expand=True)
    for name in ("hull_normals", "mitre_limit", "depth_offset"):
        hull.prop(settings, name)


SETTINGS = {"Object": Settings(OutlineObjectSettings, OBJECT_RULES, toggle="enabled", draw=draw_object)}
