"""Methods: what runs each episode. A method turns ``--model`` and ``--judge`` into the
``PolicySpec`` of one run; the harness never looks inside.

The built-in methods are LMP and its ablations (J/F: judge-free, D/F: decomposer-free), LMP
whose generator may call the rollout tool (``lmp-rollout``, ``lmp-jf-rollout``: its effect on
success, measured against ``lmp`` and ``lmp-jf``), the rule-based planner, and the TrajGen
baseline (``langmp.baselines.trajgen``). A new method (a baseline, LMP-Adapt) is a ``Method``
passed to ``register_method``, or listed under the ``langmp.methods`` entry-point group of its
package so that ``langmp eval --methods NAME`` finds it. The ``Method`` object itself travels
to the worker
process, so its ``make_spec`` must be importable (a module-level function, not a lambda).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from importlib.metadata import entry_points
from typing import Any

from langmp.agent.adapt.settings import AdaptSettings, default_model_latency, parse_model_latency
from langmp.app.spec import RULE_BASED, AgentKind, PolicySpec
from langmp.baselines.openpi.method import openpi_spec, run_openpi_episode
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.policy.goal import GoalForm

ENTRY_POINT_GROUP = "langmp.methods"


@dataclass(frozen=True)
class MethodOptions:
    """What the command line gives every method: ``model`` (a model string, or None),
    ``judge`` (a ``--judge`` string), ``detector`` (a ``--detector`` string),
    ``policy_server`` (``--policy-server HOST:PORT``, or None), ``time_limit_s`` (robot
    seconds of an episode of a method that drives the robot itself), ``model_latency``
    (LMP-Adapt) and ``orientation`` (``--orientation``: euler or quaternion, for the DMP methods
    that do not fix their own)."""

    model: str | None = None
    judge: str = "none"
    detector: str = "sim"
    policy_server: str | None = None
    time_limit_s: float = 60.0
    model_latency: str | None = None
    """``--model-latency`` of LMP-Adapt: seconds of simulated latency, ``real``, or None (the
    default for the generator, ``langmp.agent.adapt.settings.default_model_latency``)."""
    orientation: str = Orientation.EULER


@dataclass(frozen=True)
class Method:
    """A named way to run an episode.

    ``uses_model``: it needs ``--model``; ``uses_judge``: it refines from ``--judge`` feedback
    (judge-free methods ignore ``--judge``). ``make_spec`` builds the run's policies from the
    options; ``column`` is its Table I header. ``run_episode``, when given, runs each episode
    in place of Algorithm 1 (a baseline that drives the robot itself) and returns its record.
    """

    name: str
    column: str
    description: str
    uses_model: bool
    uses_judge: bool
    make_spec: Callable[[MethodOptions], PolicySpec]
    run_episode: Callable[[Any], Any] | None = None
    orientation: Orientation | None = None
    """The orientation the method fixes (the ``*-quat`` methods); None: ``--orientation``."""

    def orientation_for(self, options: MethodOptions) -> Orientation:
        """What this method's DMPs use under ``options``."""
        return self.orientation or Orientation.parse(options.orientation)

    def spec(self, options: MethodOptions) -> PolicySpec:
        """The run's policies, after checking that the options give what this method needs."""
        if self.uses_model and options.model is None:
            raise InvalidInputError(
                f"method {self.name!r} needs a model: pass --model PROVIDER:MODEL (or replay:, "
                "manual:DIR)"
            )
        if self.uses_judge and not PolicySpec.parse(judge=options.judge).judge.enabled:
            raise InvalidInputError(
                f"method {self.name!r} refines from a judge's feedback: pass --judge sim, "
                f"vlm:MODEL or human (got {options.judge!r}); its judge-free ablation is "
                f"{self.name + '-jf'!r}"
            )
        return self.make_spec(options)


def lmp_spec(
    options: MethodOptions,
    *,
    decomposer: bool,
    judge: bool,
    generator_tools: str = "none",
    goal_form: str = GoalForm.PAPER,
    orientation: str | None = None,
) -> PolicySpec:
    """LMP with its ablation switches: the model decomposes (unless D/F) and generates, with
    ``generator_tools`` offered to the generator (``--generator-tools``), and the paper's goals
    or the extended ones; ``orientation`` None follows ``--orientation``."""
    model = options.model or RULE_BASED
    return PolicySpec.parse(
        model,
        model,
        options.judge if judge else "none",
        options.detector,
        decomposer_free=not decomposer,
        generator_tools=generator_tools,
        goal_form=goal_form,
        orientation=orientation or options.orientation,
    )


def lmp_adapt_spec(options: MethodOptions, *, judge: bool) -> PolicySpec:
    """LMP-Adapt: LMP whose motions follow their target and are re-generated while they run,
    with the model latency of ``--model-latency``."""
    spec = lmp_spec(options, decomposer=True, judge=judge)
    latency = (
        parse_model_latency(options.model_latency)
        if options.model_latency is not None
        else default_model_latency(spec.generator.model)
    )
    return replace(spec, adapt=AdaptSettings(model_latency_s=latency))


def rule_based_spec(options: MethodOptions, orientation: str | None = None) -> PolicySpec:
    """The rule-based planner decomposes and generates; it does not take a judge.
    ``orientation`` None follows ``--orientation``."""
    return PolicySpec.parse(
        RULE_BASED,
        RULE_BASED,
        "none",
        options.detector,
        orientation=orientation or options.orientation,
    )


def trajgen_spec(options: MethodOptions) -> PolicySpec:
    """TrajGen: the model writes the programs; no decomposer, no judge; the same detector."""
    return PolicySpec.parse(
        RULE_BASED,
        options.model or RULE_BASED,
        "none",
        options.detector,
        decomposer_free=True,
        agent=AgentKind.TRAJGEN,
    )


_REGISTRY: dict[str, Method] = {}


def register_method(method: Method) -> Method:
    """Add ``method`` (its name must be new)."""
    if method.name in _REGISTRY:
        raise InvalidInputError(f"method {method.name!r} is already registered")
    _REGISTRY[method.name] = method
    return method


def _load_entry_points() -> None:
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        if entry.name not in _REGISTRY:
            loaded = entry.load()
            method = loaded() if callable(loaded) and not isinstance(loaded, Method) else loaded
            if not isinstance(method, Method):
                raise InvalidInputError(
                    f"entry point {entry.name!r} of {ENTRY_POINT_GROUP!r} gives "
                    f"{type(method).__name__}, not a langmp.eval.Method"
                )
            register_method(method)


def methods() -> tuple[Method, ...]:
    """Every registered method, built-in ones first."""
    _load_entry_points()
    return tuple(_REGISTRY.values())


def get_method(name: str) -> Method:
    key = name.strip().lower()
    if key not in _REGISTRY:
        _load_entry_points()
    try:
        return _REGISTRY[key]
    except KeyError:
        raise UnknownNameError(
            f"unknown method {name!r}; methods: {', '.join(_REGISTRY)}"
        ) from None


def parse_methods(text: str) -> tuple[Method, ...]:
    """``--methods``: names joined by commas, each once."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InvalidInputError(
            f"--methods is empty; pass names joined by ',' from: {', '.join(_REGISTRY)}"
        )
    return tuple(dict.fromkeys(get_method(n) for n in names))


_PAPER, _EXTENDED = GoalForm.PAPER, GoalForm.EXTENDED
_LMP_METHODS: tuple[tuple[str, str, bool, bool, str, str, GoalForm], ...] = (
    # name, column, decomposer, judge, description, --generator-tools, --goal-form
    ("lmp", "LMP", True, True, "the model decomposes and generates; the judge refines", "none",
     _PAPER),
    ("lmp-jf", "LMP J/F", True, False, "LMP without the judge", "none", _PAPER),
    ("lmp-df", "LMP D/F", False, True, "the model generates the whole task; the judge refines",
     "none", _PAPER),
    ("lmp-jf-df", "LMP J/F D/F", False, False, "LMP without the judge and the decomposer", "none",
     _PAPER),
    # beyond the paper, measured against lmp and lmp-jf
    ("lmp-rollout", "LMP+rollout", True, True,
     "LMP whose generator may roll its DMPs out first (--generator-tools rollout)", "rollout",
     _PAPER),
    ("lmp-jf-rollout", "LMP J/F+rollout", True, False,
     "LMP J/F whose generator may roll out first (--generator-tools rollout)", "rollout", _PAPER),
    ("lmp-anchors", "LMP anchors", True, True,
     "LMP with the extended goal form (anchors, dx, dy)", "none", _EXTENDED),
    ("lmp-anchors-jf", "LMP anchors J/F", True, False, "LMP anchors without the judge", "none",
     _EXTENDED),
)  # fmt: skip
for _name, _column, _decomposer, _judge, _text, _tools, _goal_form in _LMP_METHODS:
    register_method(
        Method(
            _name,
            _column,
            _text,
            uses_model=True,
            uses_judge=_judge,
            make_spec=partial(
                lmp_spec,
                decomposer=_decomposer,
                judge=_judge,
                generator_tools=_tools,
                goal_form=_goal_form,
            ),
        )
    )
for _name, _column, _judge, _text in (
    ("lmp-adapt", "LMP-Adapt", True,
     "LMP whose motions follow their target and are re-generated while they run "
     "(--model-latency)"),
    ("lmp-adapt-jf", "LMP-Adapt J/F", False, "LMP-Adapt without the judge"),
):  # fmt: skip
    register_method(
        Method(
            _name,
            _column,
            _text,
            uses_model=True,
            uses_judge=_judge,
            make_spec=partial(lmp_adapt_spec, judge=_judge),
        )
    )
register_method(
    Method(
        "rule-based",
        "rule-based",
        "the rule-based planner (no model, no judge)",
        uses_model=False,
        uses_judge=False,
        make_spec=rule_based_spec,
    )
)
_QUAT = Orientation.QUATERNION
_QuaternionRow = tuple[str, str, str, bool, Callable[..., PolicySpec], dict[str, Any]]
_QUATERNION_METHODS: tuple[_QuaternionRow, ...] = (
    # name, column, description, uses_judge, spec, its switches; uses_model follows the spec
    ("rule-based-quat", "rule-based quat", "the rule-based planner, quaternion orientation "
     "(--orientation quaternion)", False, rule_based_spec, {}),
    ("lmp-quat", "LMP quat", "LMP with the quaternion orientation (--orientation quaternion)",
     True, lmp_spec, {"decomposer": True, "judge": True}),
    ("lmp-jf-quat", "LMP J/F quat", "LMP J/F with the quaternion orientation", False, lmp_spec,
     {"decomposer": True, "judge": False}),
)  # fmt: skip
"""The paper's "Other Action Representations": methods fixed to quaternion orientation, so that
one table shows them beside their Euler (yaw) originals."""
for _name, _column, _text, _judge, _spec, _switches in _QUATERNION_METHODS:
    register_method(
        Method(
            _name,
            _column,
            _text,
            uses_model=_spec is lmp_spec,
            uses_judge=_judge,
            make_spec=partial(_spec, orientation=_QUAT, **_switches),
            orientation=_QUAT,
        )
    )
register_method(
    Method(
        "trajgen",
        "TrajGen",
        "TrajGen (Kwon et al. 2024): the model writes Python that computes waypoints, run in a "
        "sandbox (no judge)",
        uses_model=True,
        uses_judge=False,
        make_spec=trajgen_spec,
    )
)
register_method(
    Method(
        "openpi",
        "pi-0.5",
        "an openpi policy server (--policy-server HOST:PORT) drives the arm in action chunks",
        uses_model=False,
        uses_judge=False,
        make_spec=openpi_spec,
        run_episode=run_openpi_episode,
    )
)
