"""The paper's baselines, run in the same harness as LMP (``langmp eval --methods``)."""
