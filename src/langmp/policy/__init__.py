"""The LMP policy: decomposer pi_D, generator pi_G, grounding prompt s_G, judges, and the
rule-based planner that fills the same interfaces without a model.

Prompts are versioned template files in ``prompts/`` (``templates.load_prompt``).
"""

from langmp.policy.calls import PolicyCall
from langmp.policy.decomposer import Decomposer, DecompositionRequest, SubtaskReply, VLMDecomposer
from langmp.policy.generator import GenerationRequest, Generator, MotionPlan, SequenceRequest
from langmp.policy.generator_schema import dmp_action_schema, dmp_sequence_schema, schema_for_dmp
from langmp.policy.goal import anchor_goal
from langmp.policy.grounding import GroundingFacts, grounding_facts, render_grounding
from langmp.policy.human_judge import HumanJudge
from langmp.policy.judge import Judge, JudgeRequest, Verdict
from langmp.policy.rule_based.decomposer import RuleBasedDecomposer, compile_task
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.subtask import Subtask, SubtaskFormatError, parse_and_validate, parse_subtask
from langmp.policy.templates import load_prompt
from langmp.policy.vlm_generator import VLMGenerator
from langmp.policy.vlm_judge import JudgeReply, VLMJudge

__all__ = [
    "Decomposer",
    "DecompositionRequest",
    "GenerationRequest",
    "Generator",
    "GroundingFacts",
    "HumanJudge",
    "Judge",
    "JudgeReply",
    "JudgeRequest",
    "MotionPlan",
    "PolicyCall",
    "RuleBasedDecomposer",
    "RuleBasedGenerator",
    "SequenceRequest",
    "Subtask",
    "SubtaskFormatError",
    "SubtaskReply",
    "VLMDecomposer",
    "VLMGenerator",
    "VLMJudge",
    "Verdict",
    "anchor_goal",
    "compile_task",
    "dmp_action_schema",
    "dmp_sequence_schema",
    "grounding_facts",
    "load_prompt",
    "parse_and_validate",
    "parse_subtask",
    "render_grounding",
    "schema_for_dmp",
]
