"""Water-jet thruster geometry and allocation (pure numpy, no Drake).

Four non-reversing jets sit at 90 deg spacing around the hull, at body angles
theta_i = 45, 135, 225, 315 deg and radius r_j. Each pushes the hull along a
fixed body direction alpha_i. By default the two rear jets (135, 225 deg) push
forward and the two front jets (45, 315 deg) push backward, each splayed
outward by ``toe_angle`` (which gives sway authority and lengthens the yaw
lever arm to r_j sin(135 deg - toe)); jets on opposite corners have opposite
moments:

    alpha = (180 - toe, +toe, -toe, 180 + toe)   for theta = (45, 135, 225, 315) deg

A jet i with thrust T_i >= 0 gives the body wrench T_i b_i,
b_i = (cos alpha_i, sin alpha_i, p_i x d_i) (Fossen 2021, Sec. 11.2.1, eq. 11.3),
so tau = B T with B = [b_1 .. b_4] (3 x 4).

Allocation (optimal, in closed form). B has rank 3, so its null space is one
direction n (for the default geometry the columns sum to zero: n is
(1, 1, 1, 1) / 2, the jets "positively span" the plane), and every T with
B T = w is T = B^+ w + mu n. The allocator solves two tiny linear programs:

1. the yaw moment first: the largest s in [0, 1] such that some T in
   [0, T_max]^4 gives (0, 0, s N);
2. then the force: the largest lambda in [0, 1] such that some T in
   [0, T_max]^4 gives (lambda X, lambda Y, s N), i.e. the largest feasible
   fraction of the requested force along its own direction.

With T = a + lambda b + mu n (a = B^+ (0, 0, s N), b = B^+ (X, Y, 0)) each
bound 0 <= T_i <= T_max is a strip in the (lambda, mu) plane; eliminating mu
(every lower bound on mu must stay below every upper bound) leaves at most 16
linear conditions on lambda, and the optimum is the smallest of their ratios:
the LP's optimal vertex, found without an iterative solver. At the optimum mu is
the one nearest 0 (the least-norm solution when the wrench fits: then one jet
idles). ``tests/systems/test_allocation.py`` checks it against
``scipy.optimize.linprog`` on thousands of random wrenches.

The controller's per-tick call (:meth:`JetAllocator.allocate_floats`) runs, for the common
geometry where every jet moves mu (the default one), a straight-line copy of that arithmetic
specialised to the geometry (:func:`_straight_line_allocation`): the same IEEE operations in
the same order, bit for bit, in about 40 % of the time. ``JetAllocator._allocate`` stays the
general code and the reference; ``tests/systems/test_allocation_bitwise.py`` compares the two.
"""


import dataclasses
import math

import numpy as np


@dataclasses.dataclass
class JetParameters:
    """Geometry and limits of the four water jets. Values are estimates for the paper's class."""

    position_angles_deg: list[float] = dataclasses.field(
        default_factory=lambda: [45.0, 135.0, 225.0, 315.0]
    )  # body angle theta_i of each jet around the hull [deg]
    radius: float = 0.12  # distance r_j of the jets from the centre [m]; estimate
    # Outward splay of the jet directions [deg]; our choice. 30, not 15: at 15 deg the
    # sway force was at most 2 T_max sin 15 = 0.26 N, so steering the velocity vector
    # saturated the jets; 30 deg doubles it (0.5 N), lengthens the yaw lever
    # r_j sin(135 - toe) from 0.104 to 0.116 m and costs 10 % of surge (cos 30 / cos 15).
    toe_angle_deg: float = 30.0
    max_thrust: float = 0.5  # T_max of one jet [N]; estimate, gives ~0.21 m/s top speed
    time_constant: float = 0.1  # first-order spin-up lag of a jet [s]; estimate

    def __post_init__(self) -> None:
        if len(self.position_angles_deg) != 4:
            raise ValueError(
                f"jets.position_angles_deg: expected 4 angles, got {len(self.position_angles_deg)}"
            )
        for name in ("radius", "max_thrust", "time_constant"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value > 0 or not math.isfinite(value):
                raise ValueError(f"jets.{name}: must be a finite number > 0, got {value!r}")
        if not 0 < self.toe_angle_deg < 90:
            raise ValueError(f"jets.toe_angle_deg: must be in (0, 90), got {self.toe_angle_deg}")

    def directions_deg(self) -> list[float]:
        """Body direction alpha_i of each jet's thrust [deg]."""
        t = self.toe_angle_deg
        return [180.0 - t, t, -t, 180.0 + t]


def allocation_matrix(p: JetParameters) -> np.ndarray:
    """B (3 x 4): column i is the wrench (X, Y, N) of jet i at unit thrust [-, -, m]."""
    B = np.zeros((3, 4))
    for i, (theta, alpha) in enumerate(zip(p.position_angles_deg, p.directions_deg())):
        th, al = math.radians(theta), math.radians(alpha)
        px, py = p.radius * math.cos(th), p.radius * math.sin(th)
        dx, dy = math.cos(al), math.sin(al)
        B[:, i] = [dx, dy, px * dy - py * dx]
    return B


class JetAllocator:
    """Optimal allocation for a fixed 3 x 4 matrix B (see the module docstring).

    The pseudo-inverse and the null direction are computed once; the per-call
    arithmetic is on Python floats, several times faster than numpy's per-call
    overhead on 3 x 4 matrices (the controller calls it at 50 Hz). When every jet moves
    mu, :meth:`allocate_floats` (and :meth:`allocate`) run the straight-line copy of
    :meth:`_allocate` built for this B by :func:`_straight_line_allocation`; otherwise
    :meth:`_allocate` itself.

    Raises:
        ValueError: when B is not 3 x 4 of rank 3 (the jets cannot make every wrench).
    """

    def __init__(self, B: np.ndarray):
        self.B = np.asarray(B, dtype=float)
        if self.B.shape != (3, 4):
            raise ValueError(f"jets: the allocation matrix must be 3 x 4, got {self.B.shape}")
        _, singular, vt = np.linalg.svd(self.B)
        if singular[-1] <= 1e-9 * singular[0]:
            raise ValueError("jets: this geometry cannot produce every planar wrench "
                             "(allocation matrix of rank < 3)")
        self._pinv = [tuple(map(float, row)) for row in np.linalg.pinv(self.B)]
        # Requests beyond these [per N of T_max] exceed what the jets can give along any
        # direction (twice the sums of the columns' force norms and moments); cutting a
        # request to them along its own direction leaves the optimum unchanged.
        self._force_cap = 2.0 * float(np.sum(np.hypot(self.B[0], self.B[1])))
        self._moment_cap = 2.0 * float(np.sum(np.abs(self.B[2])))
        null = vt[-1] if vt[-1].sum() >= 0 else -vt[-1]
        self.null = tuple(map(float, null))  # unit null direction n of B
        self._every_jet_moves_mu = all(abs(v) > 1e-12 for v in self.null)
        # Step 1 in closed form: the pure yaw moments the jets can make form an interval
        # [down, up] that scales with T_max, so s = min(1, limit / N). Found once by the LP
        # with T_max = 1 and a moment far beyond reach.
        probe = 1e6
        self._yaw_up = self._largest_fraction(
            (0.0, 0.0, 0.0, 0.0), self._particular(0.0, 0.0, probe), 1.0)[0] * probe
        self._yaw_down = -self._largest_fraction(
            (0.0, 0.0, 0.0, 0.0), self._particular(0.0, 0.0, -probe), 1.0)[0] * probe
        self._allocate_floats = (
            _straight_line_allocation(self._pinv, self.null, self._force_cap, self._moment_cap,
                                      self._yaw_up, self._yaw_down)
            if self._every_jet_moves_mu else self._allocate)

    def straight_line_constants(self):
        """(B^+ rows, null direction, force cap, moment cap, yaw up, yaw down): the constants
        of the straight-line allocation (the controller's compiled tick repeats it), or None
        when it does not apply (a jet that does not move mu: :meth:`_allocate` is used)."""
        if not self._every_jet_moves_mu:
            return None
        return (self._pinv, self.null, self._force_cap, self._moment_cap, self._yaw_up,
                self._yaw_down)

    def __reduce__(self):
        # Everything follows from B (the straight-line code is a closure, which pickle
        # cannot store): rebuild from it.
        return type(self), (self.B,)

    def _particular(self, w0: float, w1: float, w2: float) -> list[float]:
        """B^+ (w0, w1, w2): one row at a time, written out for the four jets (no
        comprehension: the controller calls it twice a tick)."""
        (a0, b0, c0), (a1, b1, c1), (a2, b2, c2), (a3, b3, c3) = self._pinv
        return [a0 * w0 + b0 * w1 + c0 * w2, a1 * w0 + b1 * w1 + c1 * w2,
                a2 * w0 + b2 * w1 + c2 * w2, a3 * w0 + b3 * w1 + c3 * w2]

    def _mu_lines(self, a, b, t_max: float):
        """The bounds on mu of each jet that moves it, mu >= lows_i + q_i lambda and
        mu <= highs_i + q_i lambda, and the bound on lambda from the jets that do not:
        (lows, highs, qs, lambda bound)."""
        lows, highs, qs = [], [], []
        best = 1.0
        for ai, bi, ni in zip(a, b, self.null):
            if abs(ni) > 1e-12:
                zero, full = -ai / ni, (t_max - ai) / ni
                lows.append(full if ni < 0 else zero)
                highs.append(zero if ni < 0 else full)
                qs.append(-bi / ni)
            elif bi > 1e-15:
                ratio = (t_max - ai) / bi
                if ratio < best:
                    best = ratio
            elif bi < -1e-15:
                ratio = -ai / bi
                if ratio < best:
                    best = ratio
        return lows, highs, qs, best

    def _largest_fraction(self, a, b, t_max: float, lines=None
                          ) -> tuple[float, float, float]:
        """(lambda*, mu_low, mu_high): the largest lambda in [0, 1] for which some mu keeps
        every a_i + lambda b_i + mu n_i in [0, t_max] (lambda = 0 must be feasible), and
        the interval of such mu at lambda*. ``lines``: :meth:`_mu_lines` of a, b, t_max
        when already computed. (Plain loops instead of min/max over generators: the same
        floats, faster.)"""
        lows, highs, qs, best = self._mu_lines(a, b, t_max) if lines is None else lines
        upper = list(zip(highs, qs))
        for p, q in zip(lows, qs):
            for big_p, big_q in upper:
                if q - big_q > 1e-15:
                    ratio = (big_p - p) / (q - big_q)
                    if ratio < best:
                        best = ratio
        if 0.0 > best:
            best = 0.0
        mu_low, mu_high = -math.inf, math.inf
        for k, (p, q) in enumerate(zip(lows, qs)):
            value = p + q * best
            if k == 0 or value > mu_low:
                mu_low = value
        for k, (p, q) in enumerate(upper):
            value = p + q * best
            if k == 0 or value < mu_high:
                mu_high = value
        return best, mu_low, mu_high

    def allocate(self, wrench, max_thrust: float) -> np.ndarray:
        """Jet thrusts T (4) in [0, max_thrust]: B T = wrench when it fits; else the yaw
        moment first (scaled down only if it alone does not fit), then the largest
        feasible fraction of the force along its direction.

        Raises:
            ValueError: for a non-finite wrench, or max_thrust not finite and > 0.
        """
        return np.array(self._allocate_floats(wrench, max_thrust))

    def allocate_floats(self, wrench, max_thrust: float) -> list[float]:
        """:meth:`allocate` as a list of floats (the controller's per-tick call: no array).
        The same floats as :meth:`_allocate`, bit for bit, for every input."""
        return self._allocate_floats(wrench, max_thrust)

    def allocate_by_lp(self, wrench, max_thrust: float) -> np.ndarray:
        """:meth:`allocate` with both steps solved by the LP (the reference the tests use):
        step 1 without its closed form, step 2 without the whole-request shortcut."""
        return np.array(self._allocate(wrench, max_thrust, closed_form_yaw=False,
                                       shortcut=False))

    def _allocate(self, wrench, max_thrust: float, closed_form_yaw: bool = True,
                  shortcut: bool = True) -> list[float]:
        x, y, n = float(wrench[0]), float(wrench[1]), float(wrench[2])
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(n)):
            raise ValueError(f"allocation: the wrench (X, Y, N) must be finite, got "
                             f"({x}, {y}, {n})")
        if not 0.0 < max_thrust < math.inf:
            raise ValueError(f"allocation: max_thrust must be a finite number > 0 [N], "
                             f"got {max_thrust!r}")
        # Solve in units of T_max (scale-free; exact for a power of two such as 0.5 N), with
        # a request beyond the jets' capacity cut to it along its own direction (so that
        # nothing overflows; the optimum is the same).
        big = max(abs(x), abs(y))
        if big > self._force_cap * max_thrust:
            x, y = x / big, y / big
            h = math.hypot(x, y)
            x, y = self._force_cap * x / h, self._force_cap * y / h
        else:
            x, y = x / max_thrust, y / max_thrust
        n = math.copysign(self._moment_cap, n) if abs(n) > self._moment_cap * max_thrust \
            else n / max_thrust
        turn = self._particular(0.0, 0.0, n)
        if not closed_form_yaw:
            s, _, _ = self._largest_fraction((0.0, 0.0, 0.0, 0.0), turn, 1.0)
        elif n > 0:  # step 1 in closed form (in units of T_max): s = min(1, limit / N)
            s = 1.0 if n <= self._yaw_up else self._yaw_up / n
        elif n < 0:
            s = 1.0 if n >= self._yaw_down else self._yaw_down / n
        else:
            s = 1.0
        t0, t1, t2, t3 = turn
        a = [s * t0, s * t1, s * t2, s * t3]
        b = self._particular(x, y, 0.0)
        null = self.null
        lines = self._mu_lines(a, b, 1.0)
        if shortcut and self._every_jet_moves_mu:
            # The common case first: the whole request fits (lambda = 1), i.e. every lower
            # bound on mu is below every upper bound. With this margin each of the LP's
            # ratios is > 1, so it would give lambda = 1 and these same bounds (the same
            # floats: q * 1.0 = q); tests/systems/test_allocation_fast.py checks it.
            # (Conditional expressions for min and max: the same results, as the builtins
            # keep the first of equal values, without a call.)
            lows, highs, qs, _ = lines
            mu_low, mu_high = lows[0] + qs[0], highs[0] + qs[0]
            for low, high, q in zip(lows, highs, qs):
                low, high = low + q, high + q
                mu_low = low if low > mu_low else mu_low
                mu_high = high if high < mu_high else mu_high
            if mu_low + 1e-12 < mu_high:
                mu = mu_low if mu_low > 0.0 else 0.0
                mu = mu_high if mu_high < mu else mu
                thrusts = []
                for ai, bi, ni in zip(a, b, null):
                    value = ai + bi + mu * ni
                    value = 0.0 if 0.0 > value else value
                    thrusts.append((1.0 if 1.0 < value else value) * max_thrust)
                return thrusts
        lam, mu_low, mu_high = self._largest_fraction(a, b, 1.0, lines)
        mu = min(max(0.0, mu_low), mu_high) if mu_low <= mu_high else 0.5 * (mu_low + mu_high)
        return [min(max(ai + lam * bi + mu * ni, 0.0), 1.0) * max_thrust
                for ai, bi, ni in zip(a, b, null)]


def _straight_line_allocation(pinv, null, force_cap: float, moment_cap: float,
                              yaw_up: float, yaw_down: float):
    """``JetAllocator._allocate(wrench, max_thrust)`` for a B whose every jet moves mu, as
    one straight-line function of the wrench: the loops over the four jets and the LP's
    16 ratio candidates written out, on locals, with the constants of B bound once.

    Every result is the float ``_allocate`` gives, bit for bit (signed zeros included), for
    every input: each arithmetic expression is the same IEEE operation on the same operands
    in the same order, and each rewrite below is exact:

    - ``isfinite(v)`` is ``v - v == 0.0`` for a float (inf - inf and NaN are NaN);
      ``max(|x|, |y|) > L`` is ``x > L or -L > x or y > L or -L > y``, and ``|n| > L``
      likewise (negation is exact);
    - B^+ (0, 0, n) = (a_i 0 + b_i 0) + c_i n and B^+ (x, y, 0) = (a_i x + b_i y) + c_i 0:
      the products with 0 and their sum are constants of B (kept: they fix signed zeros);
    - ``-a / n_i`` is ``(-0.0 - a) / n_i`` (``-0.0 - a`` is ``-a`` for every a, zeros
      included), so each jet's bounds on mu are ``(lo_i - a) / n_i`` and ``(hi_i - a) / n_i``
      with (lo_i, hi_i) = (-0.0, 1.0) when n_i > 0 and (1.0, -0.0) when n_i < 0; and
      ``-b / n_i`` is ``b / (-n_i)`` (rounding is symmetric in sign);
    - the shortcut's min and max start from jet 0 (comparing jet 0 with itself changes
      nothing); the LP skips the pairs (i, i) (q - q is never > 1e-15) and tests the pair
      (j, i) as ``q_i - q_j < -1e-15``, the same as ``q_j - q_i > 1e-15``; the candidates
      keep their order (lower bound i outer, upper bound j inner) and ``if ratio < best``;
    - ``m = max(m, v)`` is ``if v > m: m = v`` and ``m = min(m, v)`` is ``if v < m: m = v``
      (the builtins keep the first of equal values), as are the conditional expressions of
      ``_allocate``'s shortcut.
    """
    (pa0, pb0, pc0), (pa1, pb1, pc1), (pa2, pb2, pc2), (pa3, pb3, pc3) = pinv
    z0, z1, z2, z3 = (pa0 * 0.0 + pb0 * 0.0, pa1 * 0.0 + pb1 * 0.0,
                      pa2 * 0.0 + pb2 * 0.0, pa3 * 0.0 + pb3 * 0.0)
    c0, c1, c2, c3 = pc0 * 0.0, pc1 * 0.0, pc2 * 0.0, pc3 * 0.0
    n0, n1, n2, n3 = null
    m0, m1, m2, m3 = -n0, -n1, -n2, -n3
    lo0, lo1, lo2, lo3 = (1.0 if v < 0 else -0.0 for v in null)
    hi0, hi1, hi2, hi3 = (-0.0 if v < 0 else 1.0 for v in null)
    inf, hypot, copysign = math.inf, math.hypot, math.copysign

    def allocate(wrench, max_thrust):
        x, y, n = float(wrench[0]), float(wrench[1]), float(wrench[2])
        if not (x - x == 0.0 and y - y == 0.0 and n - n == 0.0):
            raise ValueError(f"allocation: the wrench (X, Y, N) must be finite, got "
                             f"({x}, {y}, {n})")
        if not 0.0 < max_thrust < inf:
            raise ValueError(f"allocation: max_thrust must be a finite number > 0 [N], "
                             f"got {max_thrust!r}")
        # In units of T_max, a request beyond the jets' capacity cut to it.
        limit = force_cap * max_thrust
        if x > limit or -limit > x or y > limit or -limit > y:
            big, other = abs(x), abs(y)
            big = other if other > big else big
            x, y = x / big, y / big
            h = hypot(x, y)
            x, y = force_cap * x / h, force_cap * y / h
        else:
            x, y = x / max_thrust, y / max_thrust
        limit = moment_cap * max_thrust
        n = copysign(moment_cap, n) if n > limit or -limit > n else n / max_thrust
        # Step 1 in closed form, a = s B^+ (0, 0, n); b = B^+ (x, y, 0).
        if n > 0:
            s = 1.0 if n <= yaw_up else yaw_up / n
        elif n < 0:
            s = 1.0 if n >= yaw_down else yaw_down / n
        else:
            s = 1.0
        a0 = s * (z0 + pc0 * n)
        a1 = s * (z1 + pc1 * n)
        a2 = s * (z2 + pc2 * n)
        a3 = s * (z3 + pc3 * n)
        b0 = pa0 * x + pb0 * y + c0
        b1 = pa1 * x + pb1 * y + c1
        b2 = pa2 * x + pb2 * y + c2
        b3 = pa3 * x + pb3 * y + c3
        # Jet i keeps mu in [l_i + q_i lambda, h_i + q_i lambda].
        l0, h0, q0 = (lo0 - a0) / n0, (hi0 - a0) / n0, b0 / m0
        l1, h1, q1 = (lo1 - a1) / n1, (hi1 - a1) / n1, b1 / m1
        l2, h2, q2 = (lo2 - a2) / n2, (hi2 - a2) / n2, b2 / m2
        l3, h3, q3 = (lo3 - a3) / n3, (hi3 - a3) / n3, b3 / m3
        # The whole request (lambda = 1) fits.
        mu_low, mu_high = l0 + q0, h0 + q0
        v = l1 + q1
        if v > mu_low:
            mu_low = v
        v = h1 + q1
        if v < mu_high:
            mu_high = v
        v = l2 + q2
        if v > mu_low:
            mu_low = v
        v = h2 + q2
        if v < mu_high:
            mu_high = v
        v = l3 + q3
        if v > mu_low:
            mu_low = v
        v = h3 + q3
        if v < mu_high:
            mu_high = v
        if mu_low + 1e-12 < mu_high:
            mu = 0.0
            if mu_low > 0.0:
                mu = mu_low
            if mu_high < mu:
                mu = mu_high
            v = a0 + b0 + mu * n0
            if 0.0 > v:
                v = 0.0
            if 1.0 < v:
                v = 1.0
            t0 = v * max_thrust
            v = a1 + b1 + mu * n1
            if 0.0 > v:
                v = 0.0
            if 1.0 < v:
                v = 1.0
            t1 = v * max_thrust
            v = a2 + b2 + mu * n2
            if 0.0 > v:
                v = 0.0
            if 1.0 < v:
                v = 1.0
            t2 = v * max_thrust
            v = a3 + b3 + mu * n3
            if 0.0 > v:
                v = 0.0
            if 1.0 < v:
                v = 1.0
            return [t0, t1, t2, v * max_thrust]
        # The LP step: lambda is the smallest ratio (h_j - l_i) / (q_i - q_j) over the
        # pairs with q_i - q_j > 1e-15, in the order (i, j) = (0, 1), (0, 2), ..., (3, 2).
        lam = 1.0
        d01 = q0 - q1
        d02 = q0 - q2
        d03 = q0 - q3
        d12 = q1 - q2
        d13 = q1 - q3
        d23 = q2 - q3
        if d01 > 1e-15:
            v = (h1 - l0) / d01
            if v < lam:
                lam = v
        if d02 > 1e-15:
            v = (h2 - l0) / d02
            if v < lam:
                lam = v
        if d03 > 1e-15:
            v = (h3 - l0) / d03
            if v < lam:
                lam = v
        if d01 < -1e-15:
            v = (h0 - l1) / (q1 - q0)
            if v < lam:
                lam = v
        if d12 > 1e-15:
            v = (h2 - l1) / d12
            if v < lam:
                lam = v
        if d13 > 1e-15:
            v = (h3 - l1) / d13
            if v < lam:
                lam = v
        if d02 < -1e-15:
            v = (h0 - l2) / (q2 - q0)
            if v < lam:
                lam = v
        if d12 < -1e-15:
            v = (h1 - l2) / (q2 - q1)
            if v < lam:
                lam = v
        if d23 > 1e-15:
            v = (h3 - l2) / d23
            if v < lam:
                lam = v
        if d03 < -1e-15:
            v = (h0 - l3) / (q3 - q0)
            if v < lam:
                lam = v
        if d13 < -1e-15:
            v = (h1 - l3) / (q3 - q1)
            if v < lam:
                lam = v
        if d23 < -1e-15:
            v = (h2 - l3) / (q3 - q2)
            if v < lam:
                lam = v
        if 0.0 > lam:
            lam = 0.0
        mu_low, mu_high = l0 + q0 * lam, h0 + q0 * lam
        v = l1 + q1 * lam
        if v > mu_low:
            mu_low = v
        v = l2 + q2 * lam
        if v > mu_low:
            mu_low = v
        v = l3 + q3 * lam
        if v > mu_low:
            mu_low = v
        v = h1 + q1 * lam
        if v < mu_high:
            mu_high = v
        v = h2 + q2 * lam
        if v < mu_high:
            mu_high = v
        v = h3 + q3 * lam
        if v < mu_high:
            mu_high = v
        if mu_low <= mu_high:
            mu = 0.0
            if mu_low > 0.0:
                mu = mu_low
            if mu_high < mu:
                mu = mu_high
        else:
            mu = 0.5 * (mu_low + mu_high)
        v = a0 + lam * b0 + mu * n0
        if 0.0 > v:
            v = 0.0
        if 1.0 < v:
            v = 1.0
        t0 = v * max_thrust
        v = a1 + lam * b1 + mu * n1
        if 0.0 > v:
            v = 0.0
        if 1.0 < v:
            v = 1.0
        t1 = v * max_thrust
        v = a2 + lam * b2 + mu * n2
        if 0.0 > v:
            v = 0.0
        if 1.0 < v:
            v = 1.0
        t2 = v * max_thrust
        v = a3 + lam * b3 + mu * n3
        if 0.0 > v:
            v = 0.0
        if 1.0 < v:
            v = 1.0
        return [t0, t1, t2, v * max_thrust]

    return allocate
