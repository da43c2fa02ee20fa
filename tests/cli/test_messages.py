"""Error messages print plain numbers (0.5, not np.float64(0.5)) and name the argument."""

import numpy as np
import pytest

from flightopt.allocation import sls_alloc, wls_alloc
from flightopt.exceptions import InvalidValueError


def test_bound_message_prints_plain_numbers():
    with pytest.raises(InvalidValueError) as exc:
        sls_alloc([[2.0, 1.0]], [1.0], np.array([0.0, 2.5]), np.array([1.0, 1.0]))
    assert str(exc.value) == ("umin > umax for actuator 1: 2.5 > 1.0 (lower bound above upper "
                              "bound)")


def test_integer_message_prints_plain_numbers():
    with pytest.raises(InvalidValueError, match=r"^imax must be >= 1, got -3$"):
        wls_alloc([[2.0, 1.0]], [1.0], [0, 0], [1, 1], imax=np.int64(-3))
