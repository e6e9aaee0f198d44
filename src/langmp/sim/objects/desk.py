"""The CALVIN-style desk's parts as object kinds: a drawer, a sliding door, a button wired to an
LED, a switch wired to a light bulb, and the desk (housing) they are mounted on.

Each moving part is its own scene object (so perception sees "drawer", "sliding door", "button",
"switch" by name) on one slide joint instead of a free joint (the button's plunger slides in
its fixed base); the world reads the joints and keeps the lights' state (``langmp.sim.world``).
Dimensions are ``langmp.desk_geometry``'s. Frames: the desk is built with yaw 0, x away from
the robot.
"""

from __future__ import annotations

from typing import Final

import mujoco

from langmp.desk_geometry import (
    BUTTON_STROKE_M,
    BUTTON_TRIGGER_M,
    DOOR_STROKE_M,
    DRAWER_FRONT_M,
    DRAWER_HANDLE_GAP_M,
    DRAWER_HANDLE_Z_M,
    DRAWER_STROKE_M,
    HANDLE_BAR_M,
    HOUSING_TOP_M,
    SWITCH_STROKE_M,
    SWITCH_TRIGGER_M,
)
from langmp.errors import UnknownObjectError
from langmp.sim.objects.parts import Parts, Size

_G = mujoco.mjtGeom

DRAWER_SLIDE_SUFFIX: Final = "/drawer_slide"
DOOR_SLIDE_SUFFIX: Final = "/door_slide"
BUTTON_SLIDE_SUFFIX: Final = "/button_slide"
SWITCH_SLIDE_SUFFIX: Final = "/switch_slide"

RIDE_M: Final = 0.003
"""Moving parts ride this high over the table on their slides, so the table never drags them."""

LED_OFF_RGBA: Final = (0.1, 0.25, 0.1, 1.0)
LED_ON_RGBA: Final = (0.0, 1.0, 0.0, 1.0)
"""CALVIN's LED is green when on."""
BULB_OFF_RGBA: Final = (0.75, 0.75, 0.7, 1.0)
BULB_ON_RGBA: Final = (1.0, 1.0, 0.0, 1.0)
"""CALVIN's bulb is yellow when on."""
LIGHT_SUFFIX: Final = "/light"
"""The geom of an LED or a bulb whose colour shows its state."""

ROBOT_ONLY: Final = (0, 2)
"""(contype, conaffinity) of a part that only the robot touches: the button's plunger, which
sinks into its base."""


def _robot_only(geom: mujoco.MjsGeom) -> None:
    geom.contype, geom.conaffinity = ROBOT_ONLY


def build_drawer(p: Parts, s: Size) -> None:
    """An open tray (length x, width y, height z of ``s``) on a slide toward the robot (-x). Its
    front is a panel ``DRAWER_FRONT_M`` tall, over the housing's top, with the handle (a bar
    along y ``DRAWER_HANDLE_GAP_M`` off it) high on it, so the front camera, which faces the
    robot across the desk, sees the handle over the housing."""
    p.body.add_joint(
        name=f"{p.name}{DRAWER_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[-1, 0, 0],
        range=[0.0, DRAWER_STROKE_M],
        frictionloss=2.0,
        damping=10.0,
    )
    p.body.gravcomp = 1.0
    wall = 0.008
    hx, hy, h = s[0] / 2, s[1] / 2, s[2]
    p.add(_G.mjGEOM_BOX, (hx, hy, wall / 2), (0, 0, RIDE_M + wall / 2), part="floor")
    for sign in (-1, 1):
        p.add(_G.mjGEOM_BOX, (hx, wall / 2, h / 2), (0, sign * (hy - wall / 2), RIDE_M + h / 2))
    p.add(_G.mjGEOM_BOX, (wall / 2, hy, h / 2), (hx - wall / 2, 0, RIDE_M + h / 2))
    front_h = DRAWER_FRONT_M - RIDE_M
    p.add(
        _G.mjGEOM_BOX,
        (wall / 2, hy + 0.025, front_h / 2),
        (-hx + wall / 2, 0, RIDE_M + front_h / 2),
        part="front",
    )
    bar = HANDLE_BAR_M
    dark = (0.25, 0.25, 0.28, 1.0)
    bar_x = -hx - DRAWER_HANDLE_GAP_M - bar / 2
    p.add(
        _G.mjGEOM_BOX,
        (bar / 2, 0.05, bar / 2),
        (bar_x, 0, DRAWER_HANDLE_Z_M),
        rgba=dark,
        part="handle",
    )
    for sign in (-1, 1):
        p.add(
            _G.mjGEOM_BOX,
            ((DRAWER_HANDLE_GAP_M + bar) / 2, 0.005, bar / 2),
            (-hx - (DRAWER_HANDLE_GAP_M + bar) / 2, sign * 0.045, DRAWER_HANDLE_Z_M),
            rgba=dark,
        )


def build_sliding_door(p: Parts, s: Size) -> None:
    """A panel (thickness x, width y, height z) on a slide along y; 0 is its right end."""
    p.body.add_joint(
        name=f"{p.name}{DOOR_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 1, 0],
        range=[0.0, DOOR_STROKE_M],
        frictionloss=2.0,
        damping=10.0,
    )
    p.body.gravcomp = 1.0
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, s[2] / 2), (0, 0, RIDE_M + s[2] / 2))


def build_button(p: Parts, s: Size) -> None:
    """A round plunger sprung up on a vertical slide in a square base ``BUTTON_BASE_M`` tall."""
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, BUTTON_BASE_M / 2), (0, 0, BUTTON_BASE_M / 2))
    plunger = p.body.add_body(name=f"{p.name}/plunger", pos=[0, 0, BUTTON_BASE_M], gravcomp=1.0)
    plunger.add_joint(
        name=f"{p.name}{BUTTON_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, -1],
        range=[0.0, BUTTON_STROKE_M],
        stiffness=150.0,
        springref=0.0,
        damping=2.0,
    )
    cap_h = s[2] - BUTTON_BASE_M
    geom = plunger.add_geom(
        name=f"{p.name}/plunger",
        type=_G.mjGEOM_CYLINDER,
        size=[0.3 * s[0], cap_h / 2, 0],
        pos=[0, 0, cap_h / 2],
        rgba=list(BUTTON_RGBA),
        mass=0.02,
    )
    _robot_only(geom)


def build_switch(p: Parts, s: Size) -> None:
    """A knob riding ``RIDE_M`` over the housing's top on a level slide along y, held by
    friction; pushed left (+y) past half its stroke it lights the bulb. It has no base of its
    own: a base spanning the stroke would hide from perception where the knob is."""
    p.body.add_joint(
        name=f"{p.name}{SWITCH_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 1, 0],
        range=[0.0, SWITCH_STROKE_M],
        frictionloss=2.0,
        damping=10.0,
    )
    p.body.gravcomp = 1.0
    bottom = HOUSING_TOP_M + RIDE_M
    knob_h = s[2] - bottom
    p.add(_G.mjGEOM_BOX, (s[0] / 2, s[1] / 2, knob_h / 2), (0, 0, bottom + knob_h / 2))


def build_led(p: Parts, s: Size) -> None:
    """A lens on the housing's top; the world colours it by the LED's state."""
    p.add(
        _G.mjGEOM_CYLINDER,
        (s[0] / 2, (s[2] - HOUSING_TOP_M) / 2),
        (0, 0, (s[2] + HOUSING_TOP_M) / 2),
        rgba=LED_OFF_RGBA,
        part=LIGHT_SUFFIX[1:],
    )


def build_light_bulb(p: Parts, s: Size) -> None:
    """A bulb on a short socket on the housing's top; the world colours the glass."""
    r = s[0] / 2
    socket_h = s[2] - HOUSING_TOP_M - 2 * r
    p.add(
        _G.mjGEOM_CYLINDER,
        (0.6 * r, socket_h / 2),
        (0, 0, HOUSING_TOP_M + socket_h / 2),
        rgba=(0.3, 0.3, 0.3, 1.0),
    )
    p.add(_G.mjGEOM_SPHERE, (r,), (0, 0, s[2] - r), rgba=BULB_OFF_RGBA, part=LIGHT_SUFFIX[1:])


BUTTON_BASE_M: Final = 0.02
"""The button's base stands this high; the plunger rises above it by the rest of its height."""
BUTTON_RGBA: Final = (0.9, 0.15, 0.15, 1.0)


def build_desk(p: Parts, s: Size) -> None:
    """The drawer's housing (a top, two sides and a back), centered on the closed drawer and
    ``s`` large, open toward the robot (-x) for the drawer to come out."""
    hx, hy, top = s[0] / 2, s[1] / 2, s[2]
    wall = 0.01
    p.add(_G.mjGEOM_BOX, (hx, hy, wall / 2), (0, 0, top - wall / 2), part="housing")
    side_h = (top - wall) / 2
    for sign in (-1, 1):
        p.add(_G.mjGEOM_BOX, (hx, wall / 2, side_h), (0, sign * (hy - wall / 2), side_h))
    p.add(_G.mjGEOM_BOX, (wall / 2, hy, side_h), (hx - wall / 2, 0, side_h))


LED_KIND: Final = "led"
BULB_KIND: Final = "light bulb"
BUTTON_KIND: Final = "button"
SWITCH_KIND: Final = "switch"
WIRED_KINDS: Final = frozenset({LED_KIND, BULB_KIND, BUTTON_KIND, SWITCH_KIND})
"""Kinds whose scene keeps the lights' state in ``data.userdata``."""
USERDATA_SIZE: Final = 2
"""``data.userdata`` holds [button pressed last step (0/1), LED on (0/1)]: part of MuJoCo's
integration state, so world snapshots keep the LED's state with the physics."""
_LATCH, _LED_ON = 0, 1


class DeskLights:
    """The desk's wiring, as CALVIN's: each press of the button (its plunger going past half its
    stroke) toggles the LED; the bulb is lit while the switch is past half its stroke. The
    lights' colours are written to the model so that the cameras see them."""

    def __init__(self, model: mujoco.MjModel, kinds: dict[str, str]) -> None:
        """``kinds`` maps the scene's object names to their kinds."""
        by_kind = {kind: name for name, kind in kinds.items()}

        def qpos(kind: str, suffix: str) -> int | None:
            name = by_kind.get(kind)
            return None if name is None else int(model.joint(name + suffix).qposadr[0])

        def geom(kind: str) -> int | None:
            name = by_kind.get(kind)
            return None if name is None else int(model.geom(name + LIGHT_SUFFIX).id)

        self._button = qpos(BUTTON_KIND, BUTTON_SLIDE_SUFFIX)
        self._switch = qpos(SWITCH_KIND, SWITCH_SLIDE_SUFFIX)
        self._led = geom(LED_KIND)
        self._bulb = geom(BULB_KIND)
        self.names = {k: by_kind[k] for k in (LED_KIND, BULB_KIND) if k in by_kind}
        """The scene's LED and bulb by kind."""

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Toggle the LED on a new press, then paint both lights."""
        if self._button is not None:
            pressed = float(data.qpos[self._button]) > BUTTON_TRIGGER_M
            if pressed and not data.userdata[_LATCH]:
                data.userdata[_LED_ON] = 1.0 - data.userdata[_LED_ON]
            data.userdata[_LATCH] = float(pressed)
        self.paint(model, data)

    def paint(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self._led is not None:
            model.geom_rgba[self._led] = LED_ON_RGBA if self.led_on(data) else LED_OFF_RGBA
        if self._bulb is not None:
            model.geom_rgba[self._bulb] = BULB_ON_RGBA if self.bulb_on(data) else BULB_OFF_RGBA

    def set_led(self, model: mujoco.MjModel, data: mujoco.MjData, on: bool) -> None:
        """Put the LED on or off, as a scene's start state; the button must be up."""
        if self._led is None:
            raise UnknownObjectError("this scene has no LED")
        data.userdata[_LED_ON] = float(on)
        data.userdata[_LATCH] = 0.0
        self.paint(model, data)

    def led_on(self, data: mujoco.MjData) -> bool:
        return bool(data.userdata[_LED_ON] > 0.5) if self._led is not None else False

    def bulb_on(self, data: mujoco.MjData) -> bool:
        if self._switch is None:
            return False
        return float(data.qpos[self._switch]) > SWITCH_TRIGGER_M

    def is_on(self, data: mujoco.MjData, light: str) -> bool:
        """Whether the scene's light named ``light`` (its LED or its bulb) is lit."""
        if self.names.get(LED_KIND) == light:
            return self.led_on(data)
        if self.names.get(BULB_KIND) == light:
            return self.bulb_on(data)
        raise UnknownObjectError(
            f"{light!r} is not a light of this scene; its lights: {sorted(self.names.values())}"
        )
