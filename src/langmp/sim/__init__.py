"""The simulated Franka tabletop in MuJoCo (work in progress; public API listed in ``__all__``)."""

__all__: list[str] = []
