"""What ``langmp run`` exits with, so scripts can tell success, failure and bad input apart."""

from typing import Final

EXIT_SUCCESS: Final = 0
"""The scene's checker passed."""
EXIT_TASK_FAILED: Final = 1
"""The checker failed, or the run stopped on an error before the decomposer said done."""
EXIT_BAD_INPUT: Final = 2
"""Bad arguments: nothing ran."""
EXIT_UNCHECKED: Final = 3
"""The decomposer said done, but the scene has no checker: success is unknown."""

EXIT_CODES_HELP: Final = f"""exit codes:
  {EXIT_SUCCESS}  success: the scene's checker passed
  {EXIT_TASK_FAILED}  the checker failed, or the run stopped before the task was done
  {EXIT_BAD_INPUT}  bad input (instruction, scene, policy strings, --out folder in use); nothing ran
  {EXIT_UNCHECKED}  finished, but the scene has no checker (a scene file): success is unknown
"""
