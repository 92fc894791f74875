"""Window statistics of a sampled series (discrete.homogenise.series)."""
import numpy as np
import pytest

from discrete.homogenise.series import batch_means_error


def test_q_star_standard_error_by_batch_means():
    rng = np.random.default_rng(11)
    # independent samples: the batch-means error estimates sigma / sqrt(n) (averaged over
    # many series: a 4-block estimate alone scatters by ~40 %)
    est = [batch_means_error(rng.normal(1.0, 0.3, 400)) for _ in range(400)]
    assert abs(np.mean(est) / (0.3 / np.sqrt(400)) - 1.0) < 0.1, np.mean(est)
    # a correlated series (AR(1), coefficient 0.95): the naive error understates it, the
    # batch means do not (true error of the mean ~ sigma/sqrt(n) sqrt((1+a)/(1-a)))
    a, n = 0.95, 4000
    errs, naive = [], []
    for _ in range(100):
        e = rng.normal(0.0, 1.0, n)
        x = np.empty(n)
        x[0] = e[0]
        for i in range(1, n):
            x[i] = a * x[i - 1] + e[i]
        errs.append(batch_means_error(x))
        naive.append(np.std(x) / np.sqrt(n))
    true = np.sqrt(1.0 / (1 - a * a)) / np.sqrt(n) * np.sqrt((1 + a) / (1 - a))
    assert abs(np.mean(errs) / true - 1.0) < 0.25, (np.mean(errs), true)
    assert np.mean(naive) < 0.4 * true
    with pytest.raises(ValueError, match="blocks = 1"):
        batch_means_error(np.ones(10), blocks=1)
    with pytest.raises(ValueError, match="3 samples"):
        batch_means_error(np.ones(3))


def _ar1(rng, a, n, mean=1.0, scale=0.3):
    e = rng.normal(0.0, scale * np.sqrt(1 - a * a), n)
    x = np.empty(n)
    x[0] = rng.normal(0.0, scale)
    for i in range(1, n):
        x[i] = a * x[i - 1] + e[i]
    return mean + x


def test_integrated_autocorrelation_time_of_an_ar1_series():
    from discrete.homogenise.series import integrated_autocorrelation_time
    rng = np.random.default_rng(5)
    dt = 0.01
    for a in (0.0, 0.8, 0.95):
        exact = dt * (1 + a) / (2 * (1 - a))       # dt (1/2 + sum_k a^k)
        est = integrated_autocorrelation_time(_ar1(rng, a, 200_000), dt)
        assert abs(est / exact - 1) < 0.08, (a, est, exact)
    with pytest.raises(ValueError, match="dt = -1"):
        integrated_autocorrelation_time(np.arange(20.0), -1)
    with pytest.raises(ValueError, match="constant"):
        integrated_autocorrelation_time(np.ones(20), 0.1)


def test_window_for_error_gives_that_error():
    """Windows of the predicted length, drawn independently, have window means that scatter
    by the asked relative error."""
    from discrete.homogenise.series import window_for_error
    rng = np.random.default_rng(9)
    dt, a = 0.01, 0.9
    T = window_for_error(_ar1(rng, a, 100_000), dt, 0.02)
    n = int(round(T / dt))
    means = [_ar1(rng, a, n).mean() for _ in range(300)]
    assert abs(np.std(means) / 0.02 - 1) < 0.15, (np.std(means), n)
    with pytest.raises(ValueError, match="relative_error = 0"):
        window_for_error(np.arange(20.0), dt, 0)
