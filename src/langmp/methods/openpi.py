"""The ``openpi`` method: each episode is a policy server's action chunks (pi-0.5 over openpi's
websocket wire), not Algorithm 1, so it brings its own ``run_task``."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.baselines.openpi.episode import OpenpiConfig
from langmp.baselines.openpi.task_run import run_openpi_task
from langmp.config.options import MethodOptions
from langmp.config.spec import PolicySpec
from langmp.errors import InvalidInputError
from langmp.methods.base import Method, TaskOutcome, TaskRequest
from langmp.run.agents import AgentLoop


@dataclass(frozen=True)
class OpenpiMethod(Method):
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        """No LMP policies run; this only checks that a server was named."""
        if options.policy_server is None:
            raise InvalidInputError(
                "method 'openpi' needs a running openpi policy server: pass --policy-server "
                "HOST:PORT"
            )
        return PolicySpec()

    def loop(self, policies: PolicySpec, options: MethodOptions) -> AgentLoop:
        raise InvalidInputError(
            "the openpi policy server runs a suite task: pass --task NAME (see `langmp tasks`)"
        )

    def run_task(self, request: TaskRequest) -> TaskOutcome:
        options = request.spec.options
        self.make_spec(options)
        assert options.policy_server is not None  # make_spec checks it
        result = run_openpi_task(
            request.task,
            request.seed,
            options.policy_server,
            request.out,
            config=OpenpiConfig(time_limit_s=options.time_limit_s),
            video_fps=request.video_fps,
            on_robot=request.on_robot,
        )
        return TaskOutcome(
            result.success,
            result.check,
            result.error,
            result.sim_s,
            detail=f"{result.chunks_received} chunks",
        )


METHOD = OpenpiMethod(
    "openpi",
    "pi-0.5",
    "an openpi policy server (--policy-server HOST:PORT) drives the arm in action chunks",
    uses_model=False,
    uses_judge=False,
)
