"""The rule-based planner: a grammar-driven decomposer and a path-fitting generator, no model."""
