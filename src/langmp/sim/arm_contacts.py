"""Which contacts of the MuJoCo Panda the tracking watchdog forbids: a moving arm link touching
anything, or the hand (with its wrist flange) touching the table or the world. The fingers, and
the hand on objects, may touch (``langmp.robot`` states the contract)."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from langmp.arrays import BoolArray
from langmp.sim.assets.panda import HAND_BODY, LINK_PREFIX
from langmp.sim.world import TABLE


@dataclass(eq=False)
class ArmContactClasses:
    """Which geom pairs of ``model`` may not touch: a moving arm link (the fixed base and the
    hand excluded) with anything, and the hand (with the wrist flange, link 7, that carries it;
    not the fingers) with the world or the table. The hand and its flange may push objects; a low
    push of a tall object (a can) touches the flange's loose capsule too."""

    model: mujoco.MjModel
    forbidden: BoolArray
    """(ngeom, ngeom): whether a contact between the two geoms is forbidden, either way round."""
    _last_geoms: bytes | None = field(default=None, repr=False)
    """The last contact list asked about, as bytes: while the same geoms touch, every tick asks
    the same question, answered by ``_last_pair``."""
    _last_pair: tuple[str, str] | None = field(default=None, repr=False)

    @classmethod
    def of(cls, model: mujoco.MjModel) -> ArmContactClasses:
        hand = model.body(HAND_BODY).id
        flange = model.body(f"{LINK_PREFIX}link7").id
        body = model.geom_bodyid
        bodies = np.arange(model.nbody)
        names = [model.body(b).name for b in range(model.nbody)]
        robot = np.array([n.startswith(LINK_PREFIX) for n in names])
        base = np.array([n == f"{LINK_PREFIX}link0" for n in names])
        hand_body = (bodies == hand) | (bodies == flange)
        in_hand = hand_body | (model.body_parentid == hand)
        link = robot & ~base & ~in_hand
        root_names = np.array([names[r] for r in model.body_rootid])
        static = (bodies == 0) | (root_names == TABLE)
        link, hand, static = link[body], hand_body[body], static[body]
        forbidden = (
            link[:, None]
            | link[None, :]
            | (hand[:, None] & static[None, :])
            | (hand[None, :] & static[:, None])
        )
        return cls(model, forbidden)

    def forbidden_pair(self, data: mujoco.MjData) -> tuple[str, str] | None:
        """The entities of the first forbidden contact active in ``data``, else None."""
        ncon = data.ncon
        if not ncon:
            return None
        geoms = data.contact.geom[:ncon]
        listed = geoms.tobytes()
        if listed == self._last_geoms:
            return self._last_pair
        bad = self.forbidden[geoms[:, 0], geoms[:, 1]]
        pair = None
        if bad.any():
            first = geoms[int(np.argmax(bad))]
            pair = (self.entity(int(first[0])), self.entity(int(first[1])))
        self._last_geoms, self._last_pair = listed, pair
        return pair

    def entity(self, geom: int) -> str:
        """A geom's arm link (``panda_*``), else its root body (object, ``table``, ``world``)."""
        model = self.model
        body = int(model.geom_bodyid[geom])
        name = model.body(body).name
        if name.startswith(LINK_PREFIX):
            return str(name)
        return str(model.body(int(model.body_rootid[body])).name) or "world"
