"""The ``validate`` hook: the caller's check shares the correction rounds with the schema's."""

from __future__ import annotations

import asyncio

import pytest
from model_cases import GOOD, Grasp, make_model
from vlm_servers import Step, VLMServer, texts_sent

from langmp.errors import UnknownObjectError
from langmp.models import CheckedReply, ModelRequest, RetryPolicy

REQUEST = ModelRequest(system="Grasp.", user=("Grasp the cube.",), output_schema=Grasp)
OTHER = GOOD.replace("red_cube", "mug")


def known_object(value: Grasp) -> str:
    if value.object_name != "red_cube":
        raise UnknownObjectError(f"no object {value.object_name!r}; known: red_cube")
    return value.object_name.upper()


def test_a_rejected_value_is_corrected_and_the_result_returned(
    server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(text=OTHER), Step(text=GOOD))
    with make_model("openai", server, retry=fast_retry) as model:
        checked = model.complete(REQUEST, known_object)
    assert isinstance(checked, CheckedReply)
    assert checked.result == "RED_CUBE"
    assert checked.reply.corrections == 1
    assert checked.reply.rejected == ("no object 'mug'; known: red_cube",)
    assert any("no object 'mug'; known: red_cube" in t for t in texts_sent(server.received[1]))


def test_async_twin_takes_the_hook(server: VLMServer, fast_retry: RetryPolicy) -> None:
    server.script(Step(text=GOOD))

    async def ask() -> CheckedReply[Grasp, str]:
        async with make_model("gemini", server, retry=fast_retry) as model:
            return await model.acomplete(REQUEST, known_object)

    assert asyncio.run(ask()).result == "RED_CUBE"


def test_a_bug_in_the_hook_is_not_sent_to_the_model(
    server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(text=GOOD), Step(text=GOOD))

    def broken(value: Grasp) -> float:
        return 1 / 0

    model = make_model("anthropic", server, retry=fast_retry)
    with model, pytest.raises(ZeroDivisionError):
        model.complete(REQUEST, broken)
    assert len(server.received) == 1
    assert model.usage.summary().failed_calls == 1
