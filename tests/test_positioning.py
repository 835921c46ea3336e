"""Move-and-dwell references (Jeon-2000 eq. 36, docs/design.md#positioning-references)."""

import numpy as np

from envs.core.plants.positioning import paper_moves, reference


def test_paper_reference_is_eq_36():
    t = np.linspace(0.0, 16.0, 16001)
    x, v, a, moving = reference(np.repeat(paper_moves()[None], t.size, axis=0), t)
    expected = np.zeros_like(t)
    for low, high, sign in ((0, 2, 1), (12, 14, 1), (4, 6, -1), (8, 10, -1)):
        inside = (t >= low) & (t < high)
        expected[inside] = sign * 10.0 * np.sin(np.pi * t[inside])
    np.testing.assert_allclose(a, expected, atol=1e-9)
    np.testing.assert_allclose(
        x[[2000, 6000, 10000, 14000, 16000]], [20 / np.pi, 0.0, -20 / np.pi, 0.0, 0.0], atol=1e-9
    )
    assert abs(v.max() - 20 / np.pi) < 1e-6  # peak speed 6.37 m/s
    np.testing.assert_array_equal(moving, ((t % 4.0) > 0) & ((t % 4.0) < 2.0))
    # Velocity and position are the integrals of the acceleration.
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.cumsum(a[:-1] + a[1:]) * dt / 2, v[1:], atol=1e-5)
    np.testing.assert_allclose(np.cumsum(v[:-1] + v[1:]) * dt / 2, x[1:], atol=1e-5)
