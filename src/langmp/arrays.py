"""The array types every module annotates with: float64 arrays, shapes and units documented where
each is declared."""

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
