"""Per-equation tests of the model (paper §3)."""
import math

import numpy as np
import pytest

from replication.core.config import ReplicationConfig, override
from replication.model import encoding, policy
from replication.model.network import QNetwork
from replication.model.reward import reward

CFG = ReplicationConfig()


# --- input coding ---------------------------------------------------------------------------
def test_input_units_cover_13_to_142_cm_in_62_units():
    e = encoding.unit_edges(CFG.coding)
    assert len(e) == 63 and e[0] == 13 and e[-1] == 142
    assert CFG.coding.unit_width_cm == pytest.approx(129 / 62)
    assert encoding.encode([13.0, 15.0, 142.0], CFG.coding).tolist() == [0, 0, 61]


def test_out_of_range_estimate_is_an_error_naming_the_value_and_fix():
    strict = override(CFG, **{"coding.out_of_range": "error"})
    with pytest.raises(encoding.EncodingError) as e:
        encoding.encode([20.0, 150.5], strict.coding)
    assert "150.500 cm" in str(e.value) and "out_of_range='edge'" in str(e.value)


def test_edge_rule_saturates_and_is_counted():
    idx = encoding.encode([5.0, 200.0], CFG.coding)
    assert idx.tolist() == [0, 61]
    assert encoding.outside_range([5.0, 20.0, 200.0], CFG.coding).tolist() == [True, False, True]


def test_non_finite_estimate_is_refused():
    with pytest.raises(encoding.EncodingError, match="non-finite"):
        encoding.encode([np.nan], CFG.coding)


# --- Eq. 1 -----------------------------------------------------------------------------------
def test_eq1_hidden_layer_by_hand():
    rng = np.random.default_rng(0)
    net = QNetwork.initialise(CFG.reach, 62, [rng])
    i = 7
    y = net.hidden(np.array([i]))[0]
    hand = [1 / (1 + math.exp(-sum(net.v[0, k, j] * (1.0 if k == i else 0.0) for k in range(62))))
            for j in range(CFG.reach.hidden_units)]
    np.testing.assert_allclose(y, hand, rtol=1e-12)
    z = net.q_values(y[None])[0]
    np.testing.assert_allclose(z, [sum(net.w[0, j, k] * y[j] for j in range(len(y))) for k in range(62)],
                               rtol=1e-12)


def test_initial_weights_in_the_papers_ranges():
    net = QNetwork.initialise(CFG.reach, 62, [np.random.default_rng(s) for s in range(3)])
    assert np.abs(net.v).max() <= 0.1 and np.abs(net.w).max() <= 1.0
    assert np.abs(net.v).max() > 0.09 and np.abs(net.w).max() > 0.9


# --- Eq. 2 -----------------------------------------------------------------------------------
def test_eq2_probabilities_sum_to_one_and_follow_the_formula():
    q = np.array([[1.0, 2.0, 3.0]])
    p = policy.softmax_probabilities(q, 2.0)
    np.testing.assert_allclose(p.sum(), 1.0)
    np.testing.assert_allclose(p[0], np.exp(q[0] / 2) / np.exp(q[0] / 2).sum())


def test_eq2_is_stable_at_tiny_temperature():
    q = np.array([[900.0, 1000.0, 999.0]])
    p = policy.softmax_probabilities(q, 1e-6)
    assert np.all(np.isfinite(p)) and p[0, 1] == pytest.approx(1.0)
    assert policy.sample_actions(q, 1e-6, np.array([0.999999])).tolist() == [1]


def test_sampling_matches_eq2_in_distribution():
    q = np.tile(np.array([0.0, 1.0, 2.0]), (200_000, 1))
    u = np.random.default_rng(1).random(200_000)
    k = policy.sample_actions(q, 1.0, u)
    freq = np.bincount(k, minlength=3) / len(k)
    np.testing.assert_allclose(freq, policy.softmax_probabilities(q[:1], 1.0)[0], atol=0.005)


def test_schedules_at_their_boundaries():
    r = CFG.reach
    assert policy.temperature(0, r) == 10.0
    assert policy.temperature(25_000, r) == pytest.approx(5.0)
    assert policy.temperature(50_000, r) == r.temperature_floor  # printed tau would be 0
    assert policy.temperature(60_000, r) == r.temperature_floor
    w = CFG.walk
    assert policy.learning_rate(1, w) == 0.05
    assert policy.learning_rate(200, w) == 0.05
    assert policy.learning_rate(201, w) == pytest.approx(0.025)
    assert policy.learning_rate(50_000, r) == 0.05 and policy.learning_rate(50_001, r) == 0.025
    with pytest.raises(ValueError, match="t >= 1"):
        policy.learning_rate(0, r)


# --- Eq. 3 -----------------------------------------------------------------------------------
def test_eq3_tables_for_every_reading():
    d = np.arange(9)
    assert reward(d, 4, "as_described").tolist() == [16, 9, 4, 1, 0, 0, 0, 0, 0]
    assert reward(d, 4, "as_printed").tolist() == [16, 9, 4, 1, 0, 1, 4, 9, 16]  # rises again
    assert reward(d, 0, "as_printed").tolist() == [0, 1, 4, 9, 16, 25, 36, 49, 64]  # rewards error
    assert reward(d, 0, "as_described").tolist() == [0] * 9  # teaches nothing
    assert reward(d, 0, "exact_hit").tolist() == [1, 0, 0, 0, 0, 0, 0, 0, 0]
    with pytest.raises(ValueError, match="unknown"):
        reward(d, 4, "other")


# --- Eqs. 4-5 --------------------------------------------------------------------------------
def test_eqs4_5_are_gradient_descent_on_half_squared_error():
    rng = np.random.default_rng(3)
    net = QNetwork.initialise(CFG.reach, 62, [rng])
    net.v *= 20  # away from the flat start, so the gradient is non-trivial
    unit, k, r, lr = np.array([5]), np.array([11]), np.array([7.0]), 1e-3

    def loss(v, w):
        y = 1 / (1 + np.exp(-v[0, unit[0]]))
        return 0.5 * (r[0] - y @ w[0, :, k[0]]) ** 2

    h = 1e-6
    gv = np.zeros(CFG.reach.hidden_units)
    gw = np.zeros(CFG.reach.hidden_units)
    for j in range(CFG.reach.hidden_units):
        for arr, g in ((net.v, gv), (net.w, gw)):
            idx = (0, unit[0], j) if arr is net.v else (0, j, k[0])
            old = arr[idx]
            arr[idx] = old + h
            lp = loss(net.v, net.w)
            arr[idx] = old - h
            lm = loss(net.v, net.w)
            arr[idx] = old
            g[j] = (lp - lm) / (2 * h)
    v0, w0 = net.v.copy(), net.w.copy()
    y = net.hidden(unit)
    z = net.q_values(y)
    net.update(unit, y, z, k, r, lr)
    np.testing.assert_allclose((net.v - v0)[0, unit[0]], -lr * gv, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose((net.w - w0)[0, :, k[0]], -lr * gw, rtol=1e-5, atol=1e-12)


def test_only_the_chosen_output_and_active_input_move():
    rng = np.random.default_rng(4)
    net = QNetwork.initialise(CFG.reach, 62, [rng])
    v0, w0 = net.v.copy(), net.w.copy()
    unit, k = np.array([9]), np.array([30])
    y = net.hidden(unit)
    net.update(unit, y, net.q_values(y), k, np.array([16.0]), 0.05)
    dv = np.abs(net.v - v0).sum(axis=2)[0]
    dw = np.abs(net.w - w0).sum(axis=1)[0]
    assert np.nonzero(dv)[0].tolist() == [9]
    assert np.nonzero(dw)[0].tolist() == [30]
