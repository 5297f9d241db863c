"""Wave: a vertex-stage sine displacement along object-space Z with analytic normals.

No pass of its own: it fills the vertex slot (draw/composition.py) with wave_lib.glsl's
wave_displace, so the surface, wireframe, shadow and outline vertex stages all move alike, and a
surface variant drawing no waving object leaves it out. prepare_objects gives each waving object
its uniform (its `state`, packed into its ObjectData member `wave` by object_data) and widens its
bounds by the height; only those change per frame. The phase is wrapped on the CPU in float64, so
frame 10^6 is as smooth as frame 1. With motion blur, each sample's phase is the wave's at that sample's
time (state_at). In the viewport a Free Running clock keeps a redraw timer alive
while something waves (after_frame).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import bpy
import numpy as np

from ...core.glsl_source import glsl_enum
from ...draw.composition import SlotFiller

MODES = glsl_enum("WAVE_MODE", {"X": 0, "Y": 1, "CROSSED": 2, "RADIAL": 3})  # GLSL: WAVE_MODE_X, ... (wave_lib.glsl)
NO_WAVE = np.zeros(4)  # (height, k, phase, mode): an object that does not wave
FREE_CLOCK_HZ = 30.0
_clock_start = time.monotonic()


def free_time() -> float:
    return time.monotonic() - _clock_start


def wave_uniform(settings, seconds: float) -> np.ndarray:
    """(height, k, phase, mode) for an object's wave settings; zeros when it does not wave."""
    if not settings.wave.enabled or settings.wave.height == 0.0:
        return NO_WAVE
    k = 2.0 * math.pi / settings.wave.length  # the boundary keeps it >= MIN_WAVELENGTH
    cycles = math.fmod(settings.wave.speed * seconds, 1.0)  # float64: exact periodicity
    phase = 2.0 * math.pi * (cycles + 1.0 if cycles < 0.0 else cycles)
    return np.array([settings.wave.height, k, phase, MODES[settings.wave.direction]], dtype=np.float64)


def object_wave(ob) -> np.ndarray:
    """An object's (height, k, phase, mode) this frame (NO_WAVE: it does not wave)."""
    return ob.state.get("wave", NO_WAVE)


def waves(ob) -> bool:
    return object_wave(ob)[0] != 0.0


OBJECT_DATA = (("VEC4", "wave"),)  # ObjectData.wave, read by wave_lib.glsl


def object_data(ob) -> np.ndarray:
    return object_wave(ob)


SLOT_FILLERS = (SlotFiller("vertex", "wave_displace", "wave_lib.glsl", waves),)


def prepare_objects(objects, frame) -> list:
    """Each waving object with its (height, k, phase, mode) at this frame's time, the scene's or the
    free-running clock's in an interactive viewport redraw, and its bounds widened by the height."""
    free = frame.interactive and frame.values.wave.clock == "FREE"
    seconds = free_time() if free else frame.seconds
    result = []
    for ob in objects:
        wave = wave_uniform(ob.values, seconds)
        if wave is NO_WAVE:
            result.append(ob)
            continue
        reach = np.maximum(ob.vertex_reach, (0.0, 0.0, abs(wave[0])))
        result.append(replace(ob, state={**ob.state, "wave": wave}, vertex_reach=tuple(reach)))
    return result


def state_at(ob, seconds: float):
    """A waving object's uniform at another time of the shutter (motion blur: each sample's own phase);
    None for an object that does not wave or whose wave stands still."""
    if not waves(ob) or ob.values.wave.speed == 0.0:
        return None
    return {"wave": wave_uniform(ob.values, seconds)}


def frame_stats(snapshot, plan) -> dict:
    return {"waves": sum(waves(o) for o in snapshot.objects)}


def after_frame(snapshot, interactive: bool) -> None:
    if interactive:
        request_free_clock(snapshot.values.wave.clock == "FREE" and any(waves(o) for o in snapshot.objects))


def stop() -> None:
    stop_free_clock()


def wave_reference(positions: np.ndarray, normals: np.ndarray, wave) -> tuple[np.ndarray, np.ndarray]:
    """float64 mirror of wave_displace(): displaced object-space positions and (unnormalised) normals."""
    positions = np.asarray(positions, dtype=np.float64).copy()
    normals = np.asarray(normals, dtype=np.float64).copy()
    h, k, phase, mode = (float(v) for v in wave)
    if h == 0.0:
        return positions, normals
    x, y = positions[:, 0], positions[:, 1]
    if mode == MODES["X"]:
        a = k * x + phase
        f, fx, fy = h * np.sin(a), h * k * np.cos(a), np.zeros_like(x)
    elif mode == MODES["Y"]:
        a = k * y + phase
        f, fx, fy = h * np.sin(a), np.zeros_like(x), h * k * np.cos(a)
    elif mode == MODES["CROSSED"]:
        a, b = k * x + phase, k * y + phase
        f, fx, fy = 0.5 * h * (np.sin(a) + np.sin(b)), 0.5 * h * k * np.cos(a), 0.5 * h * k * np.cos(b)
    else:
        r = np.hypot(x, y)
        a = k * r + phase
        safe_r = np.where(r > 1e-12, r, 1.0)
        f = h * np.sin(a)
        fx = np.where(r > 1e-12, h * k * np.cos(a) * x / safe_r, 0.0)
        fy = np.where(r > 1e-12, h * k * np.cos(a) * y / safe_r, 0.0)
    positions[:, 2] += f
    normals[:, 0] -= normals[:, 2] * fx
    normals[:, 1] -= normals[:, 2] * fy
    return positions, normals


# Free-running clock: a timer that redraws Shader Demo viewports, alive only while needed.
_free_clock_wanted = False


def request_free_clock(wanted: bool) -> None:
    """Called each viewport frame: start the redraw timer when a free-running wave is shown."""
    global _free_clock_wanted
    _free_clock_wanted = wanted
    if wanted and not bpy.app.timers.is_registered(_redraw_tick):
        bpy.app.timers.register(_redraw_tick, first_interval=1.0 / FREE_CLOCK_HZ)


def free_clock_running() -> bool:
    return bpy.app.timers.is_registered(_redraw_tick)


def _redraw_tick():
    global _free_clock_wanted
    if not _free_clock_wanted:
        return None  # unregisters the timer
    _free_clock_wanted = False  # the next viewport frame asks again if it still needs it
    wm = bpy.context.window_manager
    for window in (wm.windows if wm is not None else []):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()
    return 1.0 / FREE_CLOCK_HZ


def stop_free_clock() -> None:
    global _free_clock_wanted
    _free_clock_wanted = False
    if bpy.app.timers.is_registered(_redraw_tick):
        bpy.app.timers.unregister(_redraw_tick)
