"""Every test here needs PyBullet (``pip install langmp[pybullet]``); without it they skip."""

from __future__ import annotations

import pytest

pytest.importorskip("pybullet", reason="PyBullet is not installed: pip install 'langmp[pybullet]'")
