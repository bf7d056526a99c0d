"""NdiSensor: the NDI optical tracker of the paper's experiment (Sec. V.A).

The noise model is in pure functions, tested on their own:
- the tracker samples the true pose periodically (60 Hz by default);
- it adds zero-mean Gaussian noise to the position with the paper's 0.15 mm
  accuracy as the *radial* RMS, i.e. each axis has sigma = rms / sqrt 2, so
  sqrt(E[dx^2 + dy^2]) = rms; and Gaussian noise to the heading;
- each sample is delivered after a fixed latency (15 ms by default);
- a sample may drop out: with a probability per sample, and always inside
  occlusion zones (polygons in the map frame). ``measurement_valid`` is then 0
  and ``measured_pose`` holds the last valid sample.

The Gaussian and uniform draws come through random input ports, fed by Drake
RandomSources, so ``diagram.SetRandomContext(context, RandomGenerator(seed))``
makes a run reproducible.
"""


import dataclasses
import math

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import BasicVector, LeafSystem
from shapely.geometry import Point, Polygon

_NEVER = -1e9  # sample time of an empty buffer slot [s]


@dataclasses.dataclass
class NdiParameters:
    """The tracker's sampling, noise, latency and dropouts."""

    rate: float = 60.0  # sampling rate [Hz]; estimate for an NDI tracker
    position_rms: float = 0.15e-3  # radial RMS position error [m]; paper Sec. V.A (0.15 mm)
    heading_rms_deg: float = 0.2  # RMS heading error [deg]; estimate
    latency: float = 0.015  # delay from sampling to delivery [s]; estimate
    dropout_probability: float = 0.0  # chance that a sample is lost [-]
    occlusion_zones: list[list[list[float]]] = dataclasses.field(default_factory=list)
    # polygons [[x, y], ...] in metres where the markers are hidden

    def __post_init__(self) -> None:
        for name in ("rate", "position_rms", "heading_rms_deg", "latency",
                     "dropout_probability"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"sensor.ndi.{name}: expected a number, got {value!r}")
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"sensor.ndi.{name}: must be a finite number >= 0, got {value}")
        if self.rate <= 0:
            raise ValueError(f"sensor.ndi.rate: must be > 0, got {self.rate}")
        if self.dropout_probability > 1:
            raise ValueError(f"sensor.ndi.dropout_probability: must be <= 1, "
                             f"got {self.dropout_probability}")
        for k, zone in enumerate(self.occlusion_zones):
            if len(zone) < 3 or any(len(v) != 2 for v in zone):
                raise ValueError(f"sensor.ndi.occlusion_zones[{k}]: expected a polygon of "
                                 "at least 3 [x, y] vertices")
            if not Polygon(zone).is_valid:
                raise ValueError(f"sensor.ndi.occlusion_zones[{k}]: not a simple polygon")

    @property
    def period(self) -> float:
        """Sampling period [s]."""
        return 1.0 / self.rate

    def buffer_length(self) -> int:
        """Samples kept so that the delayed one is always there."""
        return int(math.ceil(self.latency / self.period)) + 2


def noisy_pose(p: NdiParameters, pose, standard_normal) -> tuple[float, float, float]:
    """The true pose plus scaled noise: sigma_xy = rms / sqrt 2, sigma_psi = heading RMS."""
    sigma_xy = p.position_rms / math.sqrt(2.0)
    sigma_psi = math.radians(p.heading_rms_deg)
    return (pose[0] + sigma_xy * standard_normal[0], pose[1] + sigma_xy * standard_normal[1],
            pose[2] + sigma_psi * standard_normal[2])


def sample_valid(p: NdiParameters, zones: list[Polygon], xy: np.ndarray, uniform: float) -> bool:
    """False when the sample drops out (uniform draw below the probability, or occluded)."""
    if uniform < p.dropout_probability:
        return False
    if not zones:
        return True
    point = Point(float(xy[0]), float(xy[1]))
    return not any(z.covers(point) for z in zones)


def delivered_sample(buffer: np.ndarray, time: float, latency: float,
                     valid_only: bool = False) -> np.ndarray | None:
    """The newest buffered row [t, x, y, psi, valid] with t + latency <= time, or None.

    With ``valid_only``, the newest such row that is valid. Rows are in time order.
    """
    for row in buffer[::-1]:
        if row[0] + latency <= time + 1e-9 and (not valid_only or row[4] > 0.5):
            return row
    return None


class NdiSensor(LeafSystem):
    """Sampled, noisy, delayed pose measurement with dropouts.

    Discrete state (one vector): a buffer of the last K samples, rows
    [t, x, y, psi, valid] oldest first, then the last valid measurement (3).
    Outputs depend on the state and time only.

    The event and the outputs are written in scalar Python over plain lists (the
    simulator calls them 60 and 50 times a simulated second); they compute what
    the pure functions :func:`noisy_pose`, :func:`sample_valid` and
    :func:`delivered_sample` define, and ``tests/systems/test_ndi_sensor.py``
    checks one against the other.

    .. pydrake_system::
        name: NdiSensor
        input_ports:
        - state
        - noise (random, Gaussian)
        - dropout_draw (random, uniform)
        output_ports:
        - measured_pose
        - measurement_valid

    Args:
        parameters: sampling, noise, latency and dropouts.
    """

    def __init__(self, parameters: NdiParameters):
        super().__init__()
        self._p = parameters
        self._zones = [Polygon(z) for z in parameters.occlusion_zones]
        self._k = parameters.buffer_length()
        self._sigma_xy = parameters.position_rms / math.sqrt(2.0)
        self._sigma_psi = math.radians(parameters.heading_rms_deg)
        self._latency = parameters.latency
        self._state_port = self.DeclareVectorInputPort("state", 6)
        self._noise_port = self.DeclareVectorInputPort(
            "noise", 3, random_type=RandomDistribution.kGaussian)
        self._dropout_port = self.DeclareVectorInputPort(
            "dropout_draw", 1, random_type=RandomDistribution.kUniform)
        empty = np.zeros((self._k, 5))
        empty[:, 0] = _NEVER
        self._buffer_size = 5 * self._k
        self._index = self.DeclareDiscreteState(BasicVector(np.concatenate([empty.ravel(),
                                                                            np.zeros(3)])))
        self.DeclarePeriodicDiscreteUpdateEvent(parameters.period, 0.0, self._sample)
        tickets = {self.xd_ticket(), self.time_ticket()}
        self._pose_port = self.DeclareVectorOutputPort(
            "measured_pose", 3, self._calc_pose, prerequisites_of_calc=tickets)
        self._valid_port = self.DeclareVectorOutputPort(
            "measurement_valid", 1, self._calc_valid, prerequisites_of_calc=tickets)

    def get_state_input_port(self):
        return self._state_port

    def get_noise_input_port(self):
        return self._noise_port

    def get_dropout_input_port(self):
        return self._dropout_port

    def get_measured_pose_output_port(self):
        return self._pose_port

    def get_measurement_valid_output_port(self):
        return self._valid_port

    def _values(self, context) -> list[float]:
        return context.get_discrete_state(self._index).get_value().tolist()

    def _sample(self, context, discrete_state) -> None:
        now = context.get_time()
        x, y, psi = self._state_port.Eval(context).tolist()[:3]
        nx, ny, npsi = self._noise_port.Eval(context).tolist()
        if self._p.dropout_probability > 0 or self._zones:  # (else every sample is valid)
            uniform = self._dropout_port.Eval(context)[0]
            valid = 1.0 if sample_valid(self._p, self._zones, (x, y), uniform) else 0.0
        else:
            valid = 1.0
        values = self._values(context)
        size = self._buffer_size
        # Remember the newest delivered valid sample before the oldest row leaves.
        # (t + latency <= now + 1e-9: the test of delivered_sample)
        latency, limit = self._latency, now + 1e-9
        last = values[size:]
        for row in range(size - 5, -1, -5):
            if values[row] + latency <= limit and values[row + 4] > 0.5:
                last = values[row + 1:row + 4]
                break
        values = values[5:size]
        values += (now, x + self._sigma_xy * nx, y + self._sigma_xy * ny,
                   psi + self._sigma_psi * npsi, valid)
        values += last
        discrete_state.get_mutable_vector(self._index).SetFromVector(values)

    def _calc_pose(self, context, output) -> None:
        values = self._values(context)
        latency, limit = self._latency, context.get_time() + 1e-9
        for row in range(self._buffer_size - 5, -1, -5):
            if values[row] + latency <= limit and values[row + 4] > 0.5:
                output.SetFromVector(values[row + 1:row + 4])
                return
        output.SetFromVector(values[self._buffer_size:])

    def _calc_valid(self, context, output) -> None:
        values = self._values(context)
        latency, limit = self._latency, context.get_time() + 1e-9
        for row in range(self._buffer_size - 5, -1, -5):
            if values[row] + latency <= limit:
                output.SetAtIndex(0, 1.0 if values[row + 4] > 0.5 else 0.0)
                return
        output.SetAtIndex(0, 0.0)
