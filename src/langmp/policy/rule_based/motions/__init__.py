"""The rule-based planner's motions: one module per family of verbs, each function building
the geometric path of one kind of subtask from a ``MotionContext`` (``registry`` maps actions
to them).
"""
