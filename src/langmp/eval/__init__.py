"""The evaluation harness behind ``langmp eval``: tasks x methods x seeds, one run folder per
episode, and the paper's Table I, failure modes and a report from the results.

``episode`` runs one episode in a worker, ``failures`` holds the rules that name a failed
episode's failure mode, ``results`` the resumable ``results.jsonl``, ``tables`` and ``report``
what is written from it, ``backends`` where episodes run (processes or Ray), ``chains`` the
long-horizon desk chains and ``harness.run_eval`` the one entry point. The tasks are
``langmp.tasks``; the methods ``langmp.methods``.
"""

from langmp.eval.harness import EvalSpec, run_eval

__all__ = ["EvalSpec", "run_eval"]
