"""A deliberately plain, per-step implementation of Exp. 1 training (Eqs. 1-5, one step at a time):
the tests' oracle and the benchmarks' reference, not used by the pipeline.  It shares no code with
:mod:`replication.model.training` except the encoder, the reward function, the trial source and
the number of random draws per step."""
import numpy as np
from scipy.special import expit

from ..core.rng import seed_rngs
from .encoding import encode
from .reward import reward
from .training import _N_DRAWS


def plain_loop_exp1(cfg, src, seed, steps):
    """An independent, deliberately plain implementation of Exp. 1 training (the oracle)."""
    r, c = cfg.reach, cfg.coding
    g_init = seed_rngs([seed], "reach_init")[0]
    v = g_init.uniform(-0.1, 0.1, (62, r.hidden_units))
    w = g_init.uniform(-1, 1, (r.hidden_units, 62))
    g = seed_rngs([seed], "exp1")[0]
    t = 0
    while t < steps:
        n = min(cfg.training.chunk_steps, steps - t)
        u = g.random((n, _N_DRAWS))  # the trainer's draws per step; the analytic body uses 0-3
        for row in u:
            t += 1
            d = 13 + 129 * row[0]
            est = src.estimate(d, row[1])
            i = int(encode(np.array([est]), c)[0])
            y = expit(v[i])
            z = y @ w
            tau = max(r.softmax_temperature0 * (r.temperature_decay_steps - t) / r.temperature_decay_steps,
                      r.temperature_floor)
            p = np.exp((z - z.max()) / tau)
            cdf = np.cumsum(p)
            k = min(int(np.sum(cdf < row[2] * cdf[-1])), 61)
            err = float(src.reach_error(13.0 + k, d, row[3], 0))
            rew = float(reward(err, r.reward_radius, r.reward_reading))
            lr = r.learning_rate0 / np.ceil(t / r.learning_rate_decay_steps)
            delta = rew - z[k]
            wk = w[:, k].copy()
            w[:, k] += lr * delta * y
            v[i] += lr * delta * wk * y * (1 - y)
    return v, w
