"""Muscle metabolic energy rate: Bhargava et al. (2004), smoothed as OpenSim 4.6's
``Bhargava2004SmoothedMuscleMetabolics`` (tanh smoothing, its default constants).

Per muscle, with excitation u, activation a, active fibre force F_a and passive fibre force F_p
(elastic + damping, both along the fibre, N), normalized fibre length l̃ and fibre velocity v
(m/s, negative when shortening), and the smooth step H(x) = ½ + ½ tanh(b x), b = 10:

* recruitment: slow = r sin(π/2 u), fast = (1 − r)(1 − cos(π/2 u)), r the slow-twitch ratio;
* muscle mass m = F0 / σ · ρ · l_opt (σ = 0.25 MPa specific tension, ρ = 1059.7 kg/m³);
* activation heat Ȧ = m (40 slow + 133 fast) (W/kg constants);
* maintenance heat Ṁ = m g(l̃) (74 slow + 111 fast), g piecewise linear through (0, 0.5),
  (0.5, 0.5), (1, 1), (1.5, 0), constant outside;
* shortening heat Ṡ = −0.25 (F_a + F_p)(1 − H(v)) v;
* mechanical work rate Ẇ = −F_a v (negative work included);
* no negative total: Ṡ ← Ṡ − E₀ H(−E₀) with E₀ = Ȧ + Ṁ + Ṡ + Ẇ;
* heat at least 1 W/kg: Ḣ = Ȧ + Ṁ + Ṡ, Ḣ ← Ḣ + (m − Ḣ) H(m − Ḣ);
* the muscle's rate Ė = Ḣ + Ẇ (W).

The whole body adds the basal rate 1.2 W/kg × body mass. OpenSim's defaults throughout
(``use_smoothing: true``; ``tests/unit/test_metabolics.py`` compares with OpenSim 4.6). The
maintenance curve g has kinks (as OpenSim's): fine as an output and a metric; a cost on it is
not twice differentiable at l̃ = 0.5, 1 and 1.5.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Bhargava2004:
    """The model's constants (OpenSim 4.6 defaults; SI units)."""

    specific_tension: float = 0.25e6     # Pa
    density: float = 1059.7              # kg/m³
    slow_twitch_ratio: float = 0.5
    activation_slow: float = 40.0        # W/kg
    activation_fast: float = 133.0
    maintenance_slow: float = 74.0
    maintenance_fast: float = 111.0
    smoothing: float = 10.0              # b of the tanh steps (velocity, power, heat rate)
    basal_coefficient: float = 1.2       # W/kg
    basal_exponent: float = 1.0
    minimum_heat_rate: float = 1.0       # W/kg

    #: the maintenance heat's dependence on normalized fibre length (points of a linear interpolant)
    LENGTH_POINTS = (0.0, 0.5, 1.0, 1.5, 10.0)
    LENGTH_VALUES = (0.5, 0.5, 1.0, 0.0, 0.0)

    def _step(self, x):
        return 0.5 + 0.5 * ca.tanh(self.smoothing * x)

    def muscle_mass(self, max_isometric_force, optimal_fiber_length):
        """kg: PCSA (F0 / specific tension) × density × optimal fibre length."""
        return max_isometric_force / self.specific_tension * self.density * optimal_fiber_length

    def rates(self, excitation, activation, active_fiber_force, passive_fiber_force, norm_fiber_length,
              fiber_velocity, max_isometric_force, optimal_fiber_length, slow_twitch_ratio=None) -> dict:
        """Per-muscle rates (W; elementwise over columns): ``activation``, ``maintenance``,
        ``shortening`` (after the no-negative-total correction), ``mechanical_work`` and
        ``total`` (heat, at least the minimum, plus work)."""
        r = self.slow_twitch_ratio if slow_twitch_ratio is None else slow_twitch_ratio
        u, v = excitation, fiber_velocity + 1e-16
        m = self.muscle_mass(max_isometric_force, optimal_fiber_length)
        slow = r * ca.sin(np.pi / 2 * u)
        fast = (1 - r) * (1 - ca.cos(np.pi / 2 * u))
        a_dot = m * (self.activation_slow * slow + self.activation_fast * fast)
        g = self.length_dependence(norm_fiber_length)
        m_dot = m * g * (self.maintenance_slow * slow + self.maintenance_fast * fast)
        alpha = 0.25 * (active_fiber_force + passive_fiber_force) * (1 - self._step(v))
        s_dot = -alpha * v
        w_dot = -active_fiber_force * fiber_velocity
        e0 = a_dot + m_dot + s_dot + w_dot
        s_dot = s_dot - e0 * self._step(-e0)
        heat = a_dot + m_dot + s_dot
        floor = self.minimum_heat_rate * m
        heat = heat + (floor - heat) * self._step(floor - heat)
        return {"activation": a_dot, "maintenance": m_dot, "shortening": s_dot, "mechanical_work": w_dot,
                "total": heat + w_dot}

    def length_dependence(self, norm_fiber_length):
        """g(l̃), elementwise."""
        x = ca.SX(norm_fiber_length) if not isinstance(norm_fiber_length, (ca.SX, ca.MX)) else norm_fiber_length
        pts, vals = ca.DM(self.LENGTH_POINTS), ca.DM(self.LENGTH_VALUES)
        return ca.vertcat(*[ca.pw_lin(x[i], pts, vals) for i in range(x.numel())])

    def basal_rate(self, body_mass: float) -> float:
        """W: basal_coefficient × body mass^basal_exponent."""
        return self.basal_coefficient * body_mass ** self.basal_exponent


__all__ = ["Bhargava2004"]
