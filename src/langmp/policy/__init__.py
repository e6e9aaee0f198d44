"""The LMP policy: decomposer, generator, grounding prompt, judges and the rule-based planner."""
