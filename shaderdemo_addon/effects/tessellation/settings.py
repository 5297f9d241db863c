"""Tessellation's settings: the scene's triangle budget, an object's factors and surface."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from ..base import Settings, tag_owner


class TessellationSceneSettings(bpy.types.PropertyGroup):
    triangle_budget: IntProperty(
        name="Triangle Budget", update=tag_owner, default=20_000_000, min=1000,
        description="Most triangles tessellation may produce for the scene; larger requests are scaled down")


class TessellationObjectSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Tessellation", update=tag_owner, default=False,
        description="Subdivide this object's triangles on the CPU before drawing (cached until it changes)")
    edge_factor: FloatProperty(
        name="Edge Factor", update=tag_owner, default=4.0, min=1.0, max=64.0,
        description="Segments along each triangle edge (the original used a fixed 4); fractional allowed")
    inside_factor: FloatProperty(
        name="Inside Factor", update=tag_owner, default=4.0, min=1.0, max=64.0,
        description="Density inside each triangle; equal to the edge factor gives a regular grid")
    partitioning: EnumProperty(
        name="Partitioning", update=tag_owner,
        items=(("INTEGER", "Integer", "Round factors up to whole segments (the original)"),
               ("FRACTIONAL_ODD", "Fractional Odd", "Odd segment counts; new vertices grow in smoothly"),
               ("FRACTIONAL_EVEN", "Fractional Even", "Even segment counts; new vertices grow in smoothly"),
               ("POW2", "Power of 2", "Round factors up to a power of two")),
        default="INTEGER", description="How factors become segment counts (as Direct3D 11's tessellator)")
    surface: EnumProperty(
        name="Surface", update=tag_owner,
        items=(("FLAT", "Flat", "New vertices on the flat triangle (the original)"),
               ("PHONG", "Phong", "Phong tessellation: vertices pulled onto the tangent planes of the corners"),
               ("PN", "PN Triangles", "Curved PN triangles (cubic Bezier patches from positions and normals)")),
        default="FLAT", description="Where the new vertices go: a low-poly sphere becomes round with Phong or PN")




SETTINGS = {"Scene": Settings(TessellationSceneSettings),
            "Object": Settings(TessellationObjectSettings, toggle="enabled")}
