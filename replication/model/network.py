"""The three-layer Q network of paper §3, batched over a leading seed axis.

Shapes: ``v`` is (S, n_inputs, H), ``w`` is (S, H, K).  Because the input is one-hot (one unit at
the depth estimate), sum_i v_ij x_i is the row ``v[s, i, :]`` of the active unit, and Eq. (4)
only moves that row.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import expit  # the logistic sigmoid, overflow-safe

from ..core.config import NetworkConfig


@dataclass
class QNetwork:
    """Weights of S independently initialised copies of one network."""

    v: np.ndarray  # (S, n_inputs, H): input -> hidden (Eq. 1)
    w: np.ndarray  # (S, H, K): hidden -> output

    @classmethod
    def initialise(cls, net: NetworkConfig, n_inputs: int, rngs) -> "QNetwork":
        """Paper §3: v ~ U(-0.1, 0.1), w ~ U(-1, 1), drawn from each seed's own Generator."""
        v = np.stack([g.uniform(-net.init_hidden_range, net.init_hidden_range,
                                (n_inputs, net.hidden_units)) for g in rngs])
        w = np.stack([g.uniform(-net.init_output_range, net.init_output_range,
                                (net.hidden_units, net.n_actions)) for g in rngs])
        return cls(v=v, w=w)

    def copy(self) -> "QNetwork":
        return QNetwork(self.v.copy(), self.w.copy())

    @property
    def n_seeds(self) -> int:
        return self.v.shape[0]

    def hidden(self, unit: np.ndarray) -> np.ndarray:
        """Eq. (1): y_j = 1 / (1 + exp(-sum_i v_ij x_i)) for the active unit of each seed, (S, H)."""
        return expit(self.v[np.arange(self.n_seeds), unit])

    def q_values(self, y: np.ndarray) -> np.ndarray:
        """z_k = sum_j w_jk y_j, the Q-value estimate of every action, (S, K)."""
        return np.matmul(y[:, None, :], self.w)[:, 0, :]

    def q_map(self) -> np.ndarray:
        """Q(x_i, k) for every input unit i and action k, (S, n_inputs, K)."""
        return np.matmul(expit(self.v), self.w)

    def update(self, unit, y, z, action, reward, lr: float) -> None:
        """Eqs. (4)-(5) for the chosen action only, both from the weights at time t.

        v_ij <- v_ij - lr (r - z_k)(-w_jk) y_j (1 - y_j) x_i,   w_jk <- w_jk - lr (r - z_k)(-y_j);
        i.e. gradient descent on (r - z_k)^2 / 2.
        """
        s = np.arange(self.n_seeds)
        delta = lr * (reward - z[s, action])
        w_k = self.w[s, :, action]
        self.w[s, :, action] = w_k + delta[:, None] * y
        self.v[s, unit, :] += delta[:, None] * w_k * y * (1.0 - y)
