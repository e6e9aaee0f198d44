"""Long-horizon chains on the CALVIN-style desk (the paper's "Long-Horizon Benchmark").

``desk_scene`` builds the desk, ``tasks`` holds CALVIN's tasks with their preconditions and
oracles, ``sequences`` draws 5-task chains and counts S1..S5, ``runner`` runs a chain in one
scene without reset and ``harness`` runs many, resumably, into the evaluation's tables.
"""
