"""Properties of the encoder (§3), the reward (Eq. 3), the softmax (Eq. 2) and the border functions
(§4.2), each checked on many random inputs from a seeded numpy Generator (reproducible; the
``hypothesis`` package is not in the locked environment)."""
import numpy as np
import pytest

from replication.core.config import InputCoding, ReplicationConfig
from replication.model.encoding import EncodingError, encode, unit_centres, unit_edges
from replication.model.policy import sample_actions, softmax_probabilities
from replication.model.reward import REWARD_READINGS, reward
from replication.study.protocol import border_from_max_q, reach_threshold
from replication.core.roles import distance_roles

N_CASES = 200


def _codings(rng):
    for _ in range(N_CASES):
        low = float(rng.uniform(0, 50))
        yield InputCoding(low_cm=low, high_cm=low + float(rng.uniform(5, 200)), n_units=int(rng.integers(2, 100)),
                          out_of_range="edge")


def test_encode_puts_every_estimate_in_its_units_receptive_field_and_is_monotone():
    rng = np.random.default_rng(24)
    for coding in _codings(rng):
        est = np.sort(rng.uniform(coding.low_cm, coding.high_cm, 50))
        idx = encode(est, coding)
        e = unit_edges(coding)
        assert np.all((idx >= 0) & (idx < coding.n_units))
        assert np.all(e[idx] <= est + 1e-9) and np.all(est <= e[idx + 1] + 1e-9)
        assert np.all(np.diff(idx) >= 0)


def test_encode_saturates_outside_the_range_under_edge_and_refuses_under_error():
    rng = np.random.default_rng(25)
    for coding in _codings(rng):
        below = coding.low_cm - rng.uniform(0.01, 100, 5)
        above = coding.high_cm + rng.uniform(0.01, 100, 5)
        assert np.all(encode(below, coding) == 0) and np.all(encode(above, coding) == coding.n_units - 1)
        strict = InputCoding(low_cm=coding.low_cm, high_cm=coding.high_cm, n_units=coding.n_units, out_of_range="error")
        with pytest.raises(EncodingError, match="outside the input range"):
            encode(np.concatenate([below, above]), strict)


def test_reward_readings_are_symmetric_bounded_and_as_described_decays_to_zero_at_the_radius():
    rng = np.random.default_rng(26)
    for _ in range(N_CASES):
        rho = float(rng.uniform(0, 10))
        d = rng.uniform(-20, 20, 40)
        for reading in REWARD_READINGS:
            r = reward(d, rho, reading)
            assert np.all(r >= 0) and np.array_equal(r, reward(-d, rho, reading))
        desc = reward(d, rho, "as_described")
        order = np.argsort(np.abs(d))
        assert np.all(np.diff(desc[order]) <= 1e-12)  # non-increasing in |d|
        assert np.all(desc <= rho ** 2 + 1e-12) and np.all(desc[np.abs(d) >= rho] == 0)
        inside = np.abs(d) <= rho
        assert np.allclose(reward(d, rho, "as_printed")[inside], desc[inside])
        assert set(np.unique(reward(d, rho, "exact_hit"))) <= {0.0, 1.0}


def test_softmax_is_a_distribution_invariant_to_shifts_that_keeps_the_best_action_most_likely():
    rng = np.random.default_rng(27)
    for _ in range(N_CASES):
        q = rng.normal(0, rng.uniform(0.1, 20), (3, int(rng.integers(2, 70))))
        tau = float(10 ** rng.uniform(-4, 2))
        p = softmax_probabilities(q, tau)
        assert np.all(np.isfinite(p)) and np.all(p >= 0) and np.allclose(p.sum(axis=-1), 1)
        assert np.allclose(p, softmax_probabilities(q + rng.normal(0, 50, (3, 1)), tau))
        assert np.array_equal(p.argmax(axis=-1), q.argmax(axis=-1))


def test_sampled_actions_are_the_inverse_cdf_of_the_softmax():
    rng = np.random.default_rng(28)
    for _ in range(N_CASES):
        q = rng.normal(0, 3, (4, int(rng.integers(2, 70))))
        tau = float(10 ** rng.uniform(-1, 1))
        u = rng.random(4)
        k = sample_actions(q, tau, u)
        cdf = np.cumsum(softmax_probabilities(q, tau), axis=-1)
        ref = [min(int(np.searchsorted(c, x * c[-1], side="left")), q.shape[-1] - 1) for c, x in zip(cdf, u)]
        far = [abs(c[r] - x * c[-1]) > 1e-9 and (r == 0 or abs(c[r - 1] - x * c[-1]) > 1e-9)
               for c, x, r in zip(cdf, u, ref)]  # away from a tie with a CDF step (rounding)
        assert all(kk == rr for kk, rr, f in zip(k, ref, far) if f)


def test_distance_roles_follow_the_sign_of_the_offset_to_the_border():
    rng = np.random.default_rng(29)
    for _ in range(N_CASES):
        border = float(rng.uniform(10, 150))
        off = rng.uniform(-30, 30, 8)
        off[np.abs(off) < 0.2] = 0.0
        roles = distance_roles(border + off, border)
        assert roles == ["border" if o == 0 else "near" if o < 0 else "far" for o in off]


def test_the_learned_border_lies_between_the_last_unit_above_the_threshold_and_the_next():
    cfg = ReplicationConfig()
    thr, c = reach_threshold(cfg), unit_centres(cfg.coding)
    rng = np.random.default_rng(30)
    q = thr + rng.normal(0, 3, (N_CASES, cfg.coding.n_units))
    b = border_from_max_q(cfg, q)
    for s in range(N_CASES):
        above = np.nonzero(q[s] > thr)[0]
        if above.size == 0:
            assert np.isnan(b[s])
        elif above[-1] == len(c) - 1:
            assert b[s] == cfg.coding.high_cm
        else:
            assert c[above[-1]] <= b[s] <= c[above[-1] + 1]
    assert np.isnan(border_from_max_q(cfg, np.full((1, len(c)), thr - 1))[0])
