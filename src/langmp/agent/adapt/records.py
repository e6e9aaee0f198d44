"""What LMP-Adapt did, for ``summary.json``: per motion and for the whole run.

Events (goal updates, requests, replies, swaps, drops) go to the transcript as they happen
(``adapt.*`` events); these are the totals and the measures of Table III.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class MotionAdaptation:
    """One executed motion. Times are simulated seconds of the robot's clock.

    ``per_dof_diff`` and ``per_dof_dtw_diff``: x_cm, y_cm, z_cm, yaw_rad, the accumulated
    absolute difference over 1000 timesteps between the motion from the original weights and
    from the last adapted ones (same start, same goal), plainly and after dynamic time warping
    (``langmp.eval.adaptation``).
    """

    subtask: str
    started_s: float
    ended_s: float = 0.0
    looks: int = 0
    """Looks used while it ran (``AdaptSettings.tracking_rate_hz`` of them per second, less
    those a slow render made late)."""
    goal_updates: int = 0
    weight_updates: int = 0
    """Replies whose weights were installed (each replaces the remaining motion)."""
    shape_changes: int = 0
    """Of those, the ones whose weights differed from the running ones."""
    requests: int = 0
    dropped: int = 0
    """Requests in flight, or replies not yet released, when the motion ended."""
    refused: int = 0
    """Replacements the envelope refused (the running motion went on)."""
    reactions: int = 0
    """Looks at which the reactive layer began steering around an obstacle."""
    reaction_times_s: list[float] = field(default_factory=list)
    """When each of those steered samples first executed."""
    swap_times_s: list[float] = field(default_factory=list)
    """When each weight update's first sample executed."""
    swap_request_times_s: list[float] = field(default_factory=list)
    """When the request behind each weight update was sent (its look's time)."""
    swap_changed: list[bool] = field(default_factory=list)
    """Whether each weight update changed the weights."""
    per_dof_diff: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    per_dof_dtw_diff: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    late_ticks: int = 0
    """Real time only: control ticks that ran more than one period behind the wall clock."""
    stalled_ticks: int = 0
    """Real time only: ticks whose own work (camera frames aside) took over one period."""
    perception_late_ticks: int = 0
    """Real time only: ticks that spent over one period in perception on the control thread
    (looks taken inline; a robot that captures renders them on a thread of their own)."""
    request_stalls: int = 0
    """Ticks whose request path (send, poll, take a reply) took over one control period: the
    control loop waiting on a model. The design keeps it 0."""
    longest_request_path_ms: float = 0.0
    first_request_s: float = 0.0
    shaping_s: float = 0.0
    """From the first request to the last weight update (0 without one): the update rate is
    measured over it."""


@dataclass
class AdaptSummary:
    """LMP-Adapt over the run: its settings and each motion's record."""

    settings: str
    latency_mode: str
    model_latency_s: float | None
    tracking_rate_hz: float
    motions: list[MotionAdaptation] = field(default_factory=list)
    goal_updates: int = 0
    weight_updates: int = 0
    shape_changes: int = 0
    reactions: int = 0
    requests: int = 0
    dropped: int = 0
    late_ticks: int = 0
    stalled_ticks: int = 0
    perception_late_ticks: int = 0
    request_stalls: int = 0
    update_rate_hz: float = 0.0
    """Weight updates per second of simulated time, from each motion's first request to its
    last update."""
    reaction_latency_s: float | None = None
    """From the scripted obstacle change to the first adapted sample executed after a look that
    saw it (set by the episode, which alone knows the script); None: none came, or no change."""

    change_motion: int | None = None
    """The motion that reacted to the scripted change (its first adapted sample after it), else
    the one during which it happened (index into ``motions``)."""

    def measures(self) -> dict[str, object]:
        """The flat measures of one episode for ``results.jsonl`` and the tables: totals, and
        the per-DoF change of the motion of the scripted change (else of the most changed)."""
        self.tally()
        chosen: MotionAdaptation | None = None
        if self.change_motion is not None:
            chosen = self.motions[self.change_motion]
        elif self.motions:
            chosen = max(self.motions, key=lambda m: sum(m.per_dof_diff))
        return {
            "latency_mode": self.latency_mode,
            "model_latency_s": self.model_latency_s,
            "goal_updates": self.goal_updates,
            "weight_updates": self.weight_updates,
            "shape_changes": self.shape_changes,
            "reactions": self.reactions,
            "requests": self.requests,
            "dropped": self.dropped,
            "late_ticks": self.late_ticks,
            "stalled_ticks": self.stalled_ticks,
            "perception_late_ticks": self.perception_late_ticks,
            "request_stalls": self.request_stalls,
            "update_rate_hz": self.update_rate_hz,
            "reaction_latency_s": self.reaction_latency_s,
            "per_dof_diff": chosen.per_dof_diff if chosen else [0.0] * 4,
            "per_dof_dtw_diff": chosen.per_dof_dtw_diff if chosen else [0.0] * 4,
        }

    def tally(self) -> None:
        """Bring the totals up to date with the motions."""
        m = self.motions
        self.goal_updates = sum(x.goal_updates for x in m)
        self.weight_updates = sum(x.weight_updates for x in m)
        self.shape_changes = sum(x.shape_changes for x in m)
        self.reactions = sum(x.reactions for x in m)
        self.requests = sum(x.requests for x in m)
        self.dropped = sum(x.dropped for x in m)
        self.late_ticks = sum(x.late_ticks for x in m)
        self.stalled_ticks = sum(x.stalled_ticks for x in m)
        self.perception_late_ticks = sum(x.perception_late_ticks for x in m)
        self.request_stalls = sum(x.request_stalls for x in m)
        span = sum(x.shaping_s for x in m)
        self.update_rate_hz = round(self.weight_updates / span, 4) if span > 0 else 0.0


def reaction(summary: AdaptSummary, change_s: float) -> tuple[float | None, int | None]:
    """From a scene change at ``change_s`` to the first changed reference executed after it:
    the reactive layer's steering, or new weights asked for after it (a look that could see
    it); and the motion it was in. Else (None, the motion during the change, or None)."""
    after = [
        (swap, i)
        for i, m in enumerate(summary.motions)
        for swap, asked, changed in zip(
            m.swap_times_s, m.swap_request_times_s, m.swap_changed, strict=True
        )
        if changed and asked >= change_s
    ] + [
        (steered, i)
        for i, m in enumerate(summary.motions)
        for steered in m.reaction_times_s
        if steered >= change_s
    ]
    if after:
        swap, index = min(after)
        return round(swap - change_s, 4), index
    during = [i for i, m in enumerate(summary.motions) if m.started_s <= change_s < m.ended_s]
    return None, (during[0] if during else None)
