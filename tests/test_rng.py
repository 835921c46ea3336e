import numpy as np

from envs.core import rng


def test_batch_row_equals_single_stream():
    batch = rng.seed_states(np.arange(10, 14))
    single = rng.seed_states(np.array([12]))
    _, u_batch = rng.uniform(batch, 5)
    _, u_single = rng.uniform(single, 5)
    np.testing.assert_array_equal(u_batch[2], u_single[0])


def test_uniform_and_normal_statistics():
    states = rng.seed_states(np.arange(4))
    states, u = rng.uniform(states, 50000)
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 0.01
    _, z = rng.normal(states, 50001)
    assert z.shape == (4, 50001)
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02


def test_streams_advance():
    states = rng.seed_states(np.array([0]))
    states2, a = rng.uniform(states, 3)
    _, b = rng.uniform(states2, 3)
    assert not np.allclose(a, b)
