"""The run's settings as typed specs, parsed once from strings at the edge and passed down.

Everything below the command line receives these objects, never the strings; a spec is
JSON-serialisable, so workers and ``langmp run --resume`` read it back from ``spec.json``.
"""

from langmp.config.options import MethodOptions
from langmp.config.run import RunSpec
from langmp.config.spec import DetectorSpec, JudgeSpec, PolicySource, PolicySpec

__all__ = ["DetectorSpec", "JudgeSpec", "MethodOptions", "PolicySource", "PolicySpec", "RunSpec"]
