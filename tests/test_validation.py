import math

import pytest

from analysis.validation import (
    ParameterError,
    choice,
    expansion_factor,
    finite,
    in_open_interval,
    integer_at_least,
    positive,
    temperature,
)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "abc", None])
def test_finite_rejects_non_finite(bad):
    with pytest.raises(ParameterError, match="x must be"):
        finite("x", bad)


def test_messages_name_parameter_and_range():
    with pytest.raises(ParameterError, match=r"strain must lie in \(0, 1\), got 1.5"):
        in_open_interval("strain", 1.5, 0.0, 1.0)
    with pytest.raises(ParameterError, match="t_hot must be > 0 K"):
        temperature("t_hot", -3.0)
    with pytest.raises(ParameterError, match="radius must be > 0 m"):
        positive("radius", 0.0, "m")
    with pytest.raises(ParameterError, match="unknown wall 'soft'; allowed: same, rigid"):
        choice("wall", "soft", ("same", "rigid"))
    with pytest.raises(ParameterError, match="N must be an integer >= 1"):
        integer_at_least("N", 0, 1)
    with pytest.raises(ParameterError, match="N must be an integer"):
        integer_at_least("N", True, 1)
    with pytest.raises(ParameterError, match=r"alpha\*\(T - T_ref\) must be > -1"):
        expansion_factor(0.01, 100.0, 300.0)


def test_valid_values_pass_through():
    assert in_open_interval("s", 0.5, 0, 1) == 0.5
    assert expansion_factor(1e-5, 400.0, 300.0) == pytest.approx(1.001)
