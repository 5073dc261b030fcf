"""The cmd_vel node on the live graph (``vehicle-sim live --cmd-vel``): Twists published from
the test's process drive the car to the commanded speed and, at steady state, the commanded yaw
rate; the bag shows the node's answers applied."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry

from vehicle_sim.analysis import bag_io
from vehicle_sim.control.twist import TwistParams
from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.nodes.cmd_vel import NODE_PARAMS, twist_params
from vehicle_sim.params import load_vehicle

from .graph_helpers import (
    DEADLINE_S,
    Probe,
    children_of,
    fresh_domain_id,
    publish_once,
    reap_launcher,
    ros_env,
)

U0, U_T, R_T = 10.0, 15.0, 0.2  # [m/s], [m/s], [rad/s]: 0.31 g, within the friction limit
SECONDS = 20.0  # [s] sim time of the run: the first Twist arrives seconds in at rate 0
SETTLE_S = 10.0  # [s] of sim time from the first Twist's effect to the last second checked


@pytest.mark.graph
@pytest.mark.slow
def test_twists_drive_the_car_to_the_commanded_speed_and_yaw_rate(tmp_path: Path) -> None:
    """From 10 m/s to 15 m/s on a 0.2 rad/s turn. Tolerances over the last second: speed
    0.05 m/s (the speed PI's slow tail, 0.014 m/s at 12 s in-process from the first tick; the
    first Twist arrives some wall time later here, seconds of sim time at rate 0: CI once saw
    0.061 m/s in a 12 s run, so the run is 20 s and the Twist must act 10 s before its end),
    yaw rate 1e-3 rad/s (0.5 %: the yaw-rate
    integral leaves no steady-state error, 1e-5 rad/s measured)."""
    domain = fresh_domain_id()
    env = ros_env(domain)
    bag = tmp_path / 'bag'
    with (tmp_path / 'live.stderr').open('wb') as err_file:
        live = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', 'live', '--rate', '0', '--cmd-vel',
             '--speed', str(U0), '--duration', str(SECONDS), '--bag', str(bag)],
            env=env, stdout=subprocess.DEVNULL, stderr=err_file, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    probe = Probe('test_twist_publisher', domain)
    nodes: dict[int, int] = {}
    twist = Twist()
    twist.linear.x, twist.angular.z = U_T, R_T
    pub = probe.node.create_publisher(Twist, '/cmd_vel', 10)
    ticks = [0]

    def on_tick(_msg: Any) -> None:  # a Twist every 5 ticks (20 Hz of sim time), as Nav2 sends
        if ticks[0] % 5 == 0:
            pub.publish(twist)
        ticks[0] += 1

    probe.node.create_subscription(Odometry, topics.CONTROL_TICK, on_tick, 10)
    try:
        probe.spin_until(lambda: ticks[0] > 0, 'the first control tick', {'live': live})
        nodes = children_of(live.pid)
        probe.spin_until(
            lambda: live.poll() is not None, 'the end of the run', timeout_s=4 * DEADLINE_S
        )
        live.wait(DEADLINE_S)
    finally:
        reap_launcher(live, nodes)
        probe.close()
    assert live.returncode == 0, (tmp_path / 'live.stderr').read_text()
    series = bag_io.read_bag(bag)
    steered = series.t[series['steering_angle'] > 0.0]
    assert steered.size and steered[0] <= SECONDS - 1.0 - SETTLE_S, (
        f'the first Twist took effect at t = {steered[:1]} s: too late to settle'
    )
    last = series.t >= SECONDS - 1.0
    assert np.max(np.abs(series['u'][last] - U_T)) < 0.05
    assert np.max(np.abs(series['r'][last] - R_T)) < 1e-3
    # the node steered and drove: its answers are what the chassis applied
    assert np.all(series['steering_angle'][last] > 0.0)
    assert np.max(series['drive_torque']) > 0.0


@pytest.mark.graph
@pytest.mark.slow
def test_before_the_first_twist_live_commands_apply_and_a_stale_twist_stops_the_car(
    tmp_path: Path,
) -> None:
    """A steer published on the command topic applies until the first Twist; one Twist only,
    then none: older than the 0.5 s timeout it is a stop, and the car stands braked at the
    end (the stop's PI brakes at its 8000 N m limit: about a second from 10 m/s)."""
    domain = fresh_domain_id()
    env = ros_env(domain)
    bag = tmp_path / 'bag'
    with (tmp_path / 'live.stderr').open('wb') as err_file:
        live = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', 'live', '--rate', '0', '--cmd-vel',
             '--speed', str(U0), '--duration', '10', '--bag', str(bag)],
            env=env, stdout=subprocess.DEVNULL, stderr=err_file, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    probe = Probe('test_twist_once', domain)
    nodes: dict[int, int] = {}
    pub = probe.node.create_publisher(Twist, '/cmd_vel', 10)
    twist = Twist()
    twist.linear.x = U_T
    ticks = [0]

    def on_tick(_msg: Any) -> None:  # one Twist, once the graph steps: a Twist that came
        if ticks[0] == 0:  # before the run began could be stale at its first tick
            pub.publish(twist)
        ticks[0] += 1

    try:
        publish_once(env, topics.CMD_STEERING, '0.05')  # acknowledged by the chassis
        nodes = children_of(live.pid)
        probe.spin_until(
            lambda: pub.get_subscription_count() > 0, 'the cmd_vel node', {'live': live}
        )
        probe.node.create_subscription(Odometry, topics.CONTROL_TICK, on_tick, 10)
        probe.spin_until(
            lambda: live.poll() is not None, 'the end of the run', timeout_s=4 * DEADLINE_S
        )
        live.wait(DEADLINE_S)
    finally:
        reap_launcher(live, nodes)
        probe.close()
    assert live.returncode == 0, (tmp_path / 'live.stderr').read_text()
    series = bag_io.read_bag(bag)
    steer = series['steering_angle']
    assert np.any(steer == 0.05)  # the live command, before the Twist
    followed = np.flatnonzero(series['drive_torque'] > 0.0)
    assert followed.size and np.all(steer[followed[0] :] != 0.05)  # then the node's answers
    end = series.t >= series.t[-1] - 1.0
    assert np.max(np.abs(series['u'][end])) < 1e-3
    assert np.all(series['brake_torque'][end] > 0.0) and np.all(series['drive_torque'][end] == 0.0)


DEFAULTS = {name: default for name, (default, _) in NODE_PARAMS.items()}


def test_the_law_takes_the_vehicle_and_the_default_gains() -> None:
    vehicle = load_vehicle('ex4_car')
    params = twist_params(dict(DEFAULTS), vehicle)
    c = vehicle.chassis
    assert (params.wheelbase, params.max_steering_angle) == (c.a + c.b, c.max_steering_angle)
    assert params.friction == vehicle.front_tyre.peak_friction == 1.2
    defaults = TwistParams(params.wheelbase, params.max_steering_angle)
    assert (params.yaw_kp, params.yaw_ki, params.speed) == (
        defaults.yaw_kp, defaults.yaw_ki, defaults.speed,
    )  # fmt: skip


@pytest.mark.parametrize(
    ('name', 'value', 'allowed'),
    [
        ('yaw_ki', -1.0, 'in [0, 100]'),
        ('lateral_fraction', 1.5, 'in [0, 1]'),
        ('max_drive_torque', 3e4, 'in [0, 20000]'),
        ('timeout', float('inf'), 'in [0, 3600]'),
        ('control_period', 0, 'an integer in [1, 1000] steps'),
    ],
)
def test_a_bad_parameter_is_named_with_its_value_and_what_is_allowed(
    name: str, value: float, allowed: str
) -> None:
    with pytest.raises(ParameterError) as err:
        twist_params({**DEFAULTS, name: value}, load_vehicle('ex4_car'))
    assert str(err.value) == f'parameter {name} = {value!r}: must be {allowed}'
