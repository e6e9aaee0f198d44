"""Kinds with a moving part on a joint: the capped bottle and the charger in its socket.

Modelling choices (real reference values; approximation):
- capped bottle: fixed to the table (the other hand holds it); the 30 mm cap turns on a hinge
  (not tighter than closed) and rises on a slide that the thread, an equality on the slide,
  holds down until the cap has turned one full turn counter-clockwise (the world then lets it
  go). A real thread also raises the cap 3 mm per turn; coupling rise to turn made the lock as
  soft as the cap's tiny inertia, so the rise is left out.
- charger: a round plug on a vertical slide joint in a fixed round socket, 2.5 cm deep
  (unplugged once lifted by that), held by 3 N of dry friction along the whole slide, its
  weight compensated (a real plug comes free once its pins are out; this one stays where it is
  let go).

The CALVIN-style desk's drawer, door, button and switch are in ``langmp.sim.objects.desk``.
"""

from __future__ import annotations

from typing import Final

import mujoco
import numpy as np

from langmp.sim.objects.groceries import build_bottle_body
from langmp.sim.objects.parts import OBJECT_CONAFFINITY, OBJECT_CONTYPE, Parts, Size

_G = mujoco.mjtGeom


CAP_RADIUS_M: Final = 0.015
"""A 30 mm PET bottle cap (28 mm PCO neck)."""
CAP_UNSCREW_RAD: Final = 2 * np.pi
"""Turn (counter-clockwise seen from above, +yaw) after which the thread lets the cap go."""
THREAD_SUFFIX: Final = "/thread"
"""Equality constraints named so hold a cap down on its bottle until it has turned free."""
CAP_HINGE_SUFFIX: Final = "/cap_hinge"
CAP_SLIDE_SUFFIX: Final = "/cap_slide"


def build_capped_bottle(p: Parts, s: Size) -> None:
    """The cap turns on a hinge (down to 0: it cannot be screwed tighter) and rises on a slide
    that the thread (an equality on the slide alone) holds at 0 until the world releases it.

    The equality leaves the hinge out: coupling the two (rise = pitch x turn) makes the
    constraint as soft as the cap's tiny rotational inertia, and a pull lifts the cap unturned.
    """
    top = build_bottle_body(p, s)
    cap_h = s[2] - top
    cap = p.body.add_body(name=f"{p.name}/cap", pos=[0, 0, top])
    cap.add_joint(
        name=f"{p.name}{CAP_HINGE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0, 0, 1],
        range=[0.0, 1.0e3],
        frictionloss=0.05,
        damping=0.002,
    )
    cap.add_joint(
        name=f"{p.name}{CAP_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        range=[0.0, 0.3],
        damping=0.01,
    )
    geom = cap.add_geom(
        name=f"{p.name}/cap",
        type=_G.mjGEOM_CYLINDER,
        size=[CAP_RADIUS_M, cap_h / 2, 0],
        pos=[0, 0, cap_h / 2],
        rgba=[0.9, 0.9, 0.9, 1.0],
        contype=OBJECT_CONTYPE,
        conaffinity=OBJECT_CONAFFINITY,
        mass=0.003,
    )
    geom.condim = 4
    if p.spec is not None:
        thread = p.spec.add_equality(
            type=mujoco.mjtEq.mjEQ_JOINT,
            name=f"{p.name}{THREAD_SUFFIX}",
            name1=f"{p.name}{CAP_SLIDE_SUFFIX}",
        )
        thread.data = np.zeros(len(thread.data))
        thread.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]


PLUG_DEPTH_M: Final = 0.025
"""How deep the plug sits in its socket: lifted by this much, it is unplugged."""
PLUG_HOLD_N: Final = 3.0
"""Dry friction on the plug's slide: a phone charger comes out of a socket with a few newtons."""
PLUG_SLIDE_SUFFIX: Final = "/plug_slide"
_SOCKET_BASE_M: Final = 0.005


def build_socket_with_charger(p: Parts, s: Size) -> None:
    """A round socket recess ``PLUG_DEPTH_M`` deep (a European wall socket's), and the charger's
    round plug in it on a vertical slide whose friction (``PLUG_HOLD_N``) must be overcome to
    pull it. The plug's weight is compensated: MuJoCo's dry friction is a soft constraint that
    lets a weight creep down, and a plug pulled out and let go must stay out (a real one is laid
    down beside the socket, which a slide cannot do)."""
    hole_r, wall = 0.015, 0.008
    rim = _SOCKET_BASE_M + PLUG_DEPTH_M
    p.add(_G.mjGEOM_CYLINDER, (s[0] / 2, _SOCKET_BASE_M / 2), (0, 0, _SOCKET_BASE_M / 2))
    p.ring(hole_r, wall, 0.0, rim, n=12)
    plug = p.body.add_body(name=f"{p.name}/plug", pos=[0, 0, _SOCKET_BASE_M], gravcomp=1.0)
    plug.add_joint(
        name=f"{p.name}{PLUG_SLIDE_SUFFIX}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        range=[0.0, 0.2],
        frictionloss=PLUG_HOLD_N,
        damping=2.0,
    )
    plug_h = s[2] - _SOCKET_BASE_M
    plug.add_geom(
        name=f"{p.name}/plug",
        type=_G.mjGEOM_CYLINDER,
        size=[hole_r - 0.001, plug_h / 2, 0],
        pos=[0, 0, plug_h / 2],
        rgba=[0.95, 0.95, 0.95, 1],
        contype=OBJECT_CONTYPE,
        conaffinity=OBJECT_CONAFFINITY,
        mass=0.05,
    )
