"""Eq. (2), softmax action selection, and the temperature and learning-rate schedules.

Paper §3: P_t(k) = exp(Q_t(k)/tau) / sum_b exp(Q_t(b)/tau), with tau(t) = tau_0 (nu_tau - t)/nu_tau
("decreases exponentially" in the text, linear as printed) and epsilon(t) = epsilon_0 /
ceil(t / nu_epsilon) ("decreases exponentially", a step-wise harmonic decay as printed).
Time t counts from 1, so epsilon(1) = epsilon_0 (ceil(0) = 0 would make epsilon(0) undefined).
"""
from __future__ import annotations

import math

import numpy as np

from ..core.config import NetworkConfig


def temperature(t: int, net: NetworkConfig) -> float:
    """tau(t) = tau_0 (nu_tau - t) / nu_tau, floored at ``net.temperature_floor`` (t >= nu_tau gives 0)."""
    tau = net.softmax_temperature0 * (net.temperature_decay_steps - t) / net.temperature_decay_steps
    return max(tau, net.temperature_floor)


def learning_rate(t: int, net: NetworkConfig) -> float:
    """epsilon(t) = epsilon_0 / ceil(t / nu_epsilon), for t >= 1."""
    if t < 1:
        raise ValueError(f"learning_rate is defined for t >= 1 (ceil(t/nu) = 0 at t = {t}); "
                         "steps are counted from 1")
    return net.learning_rate0 / math.ceil(t / net.learning_rate_decay_steps)


def softmax_probabilities(q: np.ndarray, tau: float) -> np.ndarray:
    """Eq. (2) along the last axis; shifted by the max so that tiny tau cannot overflow."""
    a = np.asarray(q, dtype=float) / tau
    a = a - a.max(axis=-1, keepdims=True)
    p = np.exp(a)
    return p / p.sum(axis=-1, keepdims=True)


def sample_actions(q: np.ndarray, tau: float, u: np.ndarray) -> np.ndarray:
    """Draw one action per row of ``q`` (shape (..., K)) from Eq. (2), using uniforms ``u`` (...,).

    Inverse-CDF sampling on the unnormalised weights, so one uniform per draw suffices and the
    same uniforms give the same actions however many rows are batched together.
    """
    a = q / tau
    a = a - a.max(axis=-1, keepdims=True)
    c = np.cumsum(np.exp(a), axis=-1)
    k = (c < (u * c[..., -1])[..., None]).sum(axis=-1)
    return np.minimum(k, q.shape[-1] - 1)
