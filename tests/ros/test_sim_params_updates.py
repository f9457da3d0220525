"""The simulator node's dynamic parameter updates are checked before they apply: a bad
value is refused naming the parameter and the value (ros/sim_params.check_update)."""
from types import SimpleNamespace as P

import pytest

from vehicle_sim.ros.sim_params import PARAMETERS, check_update


@pytest.mark.parametrize("name", ["lockstep_timeout", "exit_ack_timeout"])
def test_wall_time_limits_take_a_number_at_least_zero(name):
    assert check_update([P(name=name, value=2.0)]) is None
    assert check_update([P(name=name, value=0)]) is None
    assert check_update([P(name=name, value=-1.0)]) == f"'{name}' = -1.0: expected a number >= 0"
    assert check_update([P(name=name, value="soon")]) == f"'{name}' = 'soon': expected a number >= 0"
    assert check_update([P(name=name, value=True)]) == f"'{name}' = True: expected a number >= 0"


def test_exit_ack_timeout_is_automatic_by_default():
    default, doc = PARAMETERS["exit_ack_timeout"]
    assert default == 0.0 and "0 = automatic" in doc


@pytest.mark.parametrize("value", [0.0, -2.0])
def test_a_real_time_factor_set_at_run_time_must_be_positive(value):
    """(This check sat below a return and never ran: the realtime loop divides by it.)"""
    assert check_update([P(name="real_time_factor", value=value)]) == "real_time_factor must be > 0"
    assert check_update([P(name="real_time_factor", value=2.0)]) is None
