"""The generic kernel entry points refuse params no domain kernel registered hooks for."""

from typing import NamedTuple

import numpy as np
import pytest
from numba.core.errors import TypingError

from twin.kernels import engine


class UnregisteredParams(NamedTuple):
    gamma: float
    horizon: int


def test_reset_names_the_missing_registration():
    books = engine.new_books(1, 2)
    obs, state, mask = np.zeros((1, 2, 3)), np.zeros((1, 4)), np.ones(1, np.bool_)
    with pytest.raises(TypingError, match="no domain kernel registered its hooks"):
        engine.reset(UnregisteredParams(0.9, 5), (np.zeros(1),), books, obs, state, mask)
