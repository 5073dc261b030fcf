"""Tyre node: one axle's tyre model and wheel spin (``wheel:=front|rear``).

For every ``/vehicle/tyre_inputs`` message of step k it runs
:meth:`vehicle_sim.physics.wheel.Axle.step` on its axle's inputs and the wheel speed omega_k,
publishes the step-k force (the chassis waits for it), slip and joint state, and keeps
omega_{k+1}. The wheel starts at zero longitudinal slip (omega_0 = vx_0 / r_e). Inputs of
another run (``run_id``) are ignored with one warning; it exits 0 when its chassis announces
the end of the run, 1 when the chassis left without announcing it
(:class:`~vehicle_sim.nodes.lockstep.RunEnd`).

Run: ``ros2 run vehicle_sim tyre --ros-args -p wheel:=front -p model:=brush``
"""

from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ..control.interface import stamp_of_step
from ..graph import fields, messages, topics
from ..graph.qos import GRAPH_QOS
from ..physics.tyre_models import TYRE_MODELS
from ..physics.wheel import AxleInput
from .lockstep import EXIT_OK, LockstepError, RawInbox, RunEnd, run_node
from .ros_params import check, declare, declare_vehicle

NODE_PARAMS = {
    'wheel': ('front', 'which axle this node simulates: front or rear'),
    'model': ('', f'tyre model override: one of {", ".join(TYRE_MODELS)} ("" = preset)'),
    'run_id': messages.RUN_ID_PARAM,
}


class TyreNode(Node):
    """Simulates one axle's tyre and wheel spin, step by step as the chassis sends inputs."""

    def __init__(self, **node_options: Any) -> None:
        """``node_options`` go to rclpy's Node (a test's ``context``, ``parameter_overrides``)."""
        super().__init__('tyre', **node_options)
        values = declare(self, NODE_PARAMS)
        wheel, model = values['wheel'], values['model']
        check('wheel', wheel, wheel in topics.WHEELS, 'front or rear')
        check(
            'model', model, model in ('', *TYRE_MODELS), f'"" or one of {", ".join(TYRE_MODELS)}'
        )
        problem = messages.run_id_problem(values['run_id'])
        check('run_id', values['run_id'], not problem, problem)
        self.run_id = values['run_id']
        prefix = f'{wheel}_tyre.'
        vehicle = declare_vehicle(self, (prefix,), {f'{prefix}model': model} if model else {})
        self.wheel = wheel
        self.axle = getattr(vehicle, f'{wheel}_tyre').build()
        self.inputs = fields.axle_inputs(wheel)
        q = GRAPH_QOS
        self.pub_force = self.create_publisher(WrenchStamped, topics.tyre_force(wheel), q)
        self.pub_slip = self.create_publisher(Vector3Stamped, topics.tyre_slip(wheel), q)
        self.pub_joint = self.create_publisher(JointState, topics.wheel_joint_state(wheel), q)
        self.c_inputs = messages.tyre_inputs_codec(self.run_id)
        self.runs = messages.RunFilter(self.get_logger(), self.run_id)
        self.c_force, self.c_slip, self.c_joint = (
            messages.codec_of(layout.for_wheel(wheel)) for layout in fields.PER_WHEEL
        )
        self.inbox = RawInbox(self)
        self.inbox.subscribe(Float64MultiArray, topics.TYRE_INPUTS, q, self._on_inputs)
        self.end = RunEnd(self.inbox, self.runs)
        self.next_k = 0
        self.omega = 0.0
        self.angle = 0.0
        self.get_logger().info(f'{wheel} axle: {type(self.axle.tyre).__name__}')

    def _on_inputs(self, data: bytes) -> None:
        values = self.runs.decode(self.c_inputs, topics.TYRE_INPUTS, data)
        if values is None:
            return
        k = int(values[0])
        if k != self.next_k:
            if k > self.next_k:
                raise LockstepError(
                    f'{self.wheel} tyre: got the inputs of step {k}, expected step '
                    f'{self.next_k} (a step missing: the lockstep is broken)'
                )
            return
        dt = values[1]
        inp = AxleInput(*values[self.inputs])
        if k == 0:
            self.omega = inp.vx / self.axle.radius
        f, upd = self.axle.step(inp, self.omega, dt)
        sec, nsec = stamp_of_step(k, round(dt * 1e9))
        self.pub_force.publish(self.c_force.encode((sec, nsec, f.fx, f.fy, inp.fz, f.mz)))
        self.pub_slip.publish(self.c_slip.encode((sec, nsec, f.kappa, f.alpha, 0.0)))
        self.pub_joint.publish(
            self.c_joint.encode(
                (sec, nsec, self.angle, self.omega, self.axle.inertia * upd.omega_dot)
            )
        )
        self.angle += dt * self.omega
        self.omega = upd.omega_next
        self.next_k = k + 1

    def run(self) -> int:
        """Step on every input until the run ends; the exit code."""
        self.end.wait()
        self.get_logger().info(f'run over after step {self.next_k - 1}')
        return EXIT_OK


def main(args: list[str] | None = None) -> int:
    """Entry point of the tyre node (``ros2 run vehicle_sim tyre``); the exit code."""
    return run_node('tyre', TyreNode, args)


if __name__ == '__main__':
    sys.exit(main())
