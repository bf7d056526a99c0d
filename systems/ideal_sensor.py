"""IdealSensor: the noise-free variant of the NDI sensor, for ablations."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


class IdealSensor(LeafSystem):
    """Noise-free, delay-free, always-valid pose measurement (for ablations).

    .. pydrake_system::
        name: IdealSensor
        input_ports:
        - state
        output_ports:
        - measured_pose
        - measurement_valid
    """

    def __init__(self):
        super().__init__()
        self._state_port = self.DeclareVectorInputPort("state", 6)
        self._pose_port = self.DeclareVectorOutputPort("measured_pose", 3, self._calc_pose)
        self._valid_port = self.DeclareVectorOutputPort(
            "measurement_valid", 1, lambda context, output: output.SetFromVector([1.0]),
            prerequisites_of_calc={self.nothing_ticket()})

    def get_state_input_port(self):
        return self._state_port

    def get_measured_pose_output_port(self):
        return self._pose_port

    def get_measurement_valid_output_port(self):
        return self._valid_port

    def _calc_pose(self, context, output) -> None:
        output.SetFromVector(self._state_port.Eval(context)[:3])
