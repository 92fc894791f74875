"""Cell-list Verlet lists against a brute-force search, with periodic images, exclusions."""
import numpy as np
import pytest

from discrete.dem.neighbours import build, chunk_bounds, shift_table


def brute(x, r, skin, lo, hi, periodic, body):
    length = np.asarray(hi) - np.asarray(lo)
    out = set()
    n = len(x)
    for i in range(n):
        for j in range(i + 1, n):
            if body[i] >= 0 and body[i] == body[j]:
                continue
            d = x[i] - x[j]
            for a in range(3):
                if periodic[a]:
                    d[a] -= length[a] * np.rint(d[a] / length[a])
            if d @ d < (r[i] + r[j] + skin) ** 2:
                out.add((i, j))
    return out


@pytest.mark.parametrize("periodic", [(False, False, False), (True, True, False), (True, True, True)])
@pytest.mark.parametrize("threads", [False, True])
def test_list_matches_brute_force(periodic, threads, rng):
    n = 400
    lo, hi = (0.0, 0.0, 0.0), (0.03, 0.02, 0.025)
    x = rng.uniform(lo, hi, (n, 3))
    r = rng.uniform(0.8e-3, 1.2e-3, n)
    body = np.full(n, -1)
    body[:20] = np.repeat(np.arange(10), 2)  # ten two-sphere clumps: members excluded
    skin = 3e-4
    mats = np.zeros(n, np.int64)
    start, nbr, code, order = build(x, r, np.zeros(n, bool), body, mats, np.ones((1, 1), np.int8),
                                    np.zeros((1, 1)), 0.0, skin, lo, hi, periodic, r.max(), threads)
    assert sorted(order) == list(range(n))
    shifts = shift_table(lo, hi, periodic)
    got = set()
    for s in range(n):
        i = order[s]
        for k in range(start[s], start[s + 1]):
            assert nbr[k] > s  # a half list over ranks
            j = order[nbr[k]]
            d = x[i] - x[j] + shifts[code[k]]
            assert d @ d < (r[i] + r[j] + skin) ** 2  # the stored image is the near one
            got.add((min(i, j), max(i, j)))
    assert got == brute(x, r, skin, lo, hi, periodic, body)
    assert len(got) == start[-1]  # no duplicates


def test_ranks_follow_cells(rng):
    """Spheres are ranked by cell (slabs across the longest axis, a Morton curve in each):
    list partners sit close in rank (memory locality)."""
    n = 4000
    lo, hi = (0.0, 0.0, 0.0), (0.1, 0.1, 0.02)
    x = rng.uniform(lo, hi, (n, 3))
    r = np.full(n, 1e-3)
    start, nbr, code, order = build(x, r, np.zeros(n, bool), np.full(n, -1), np.zeros(n, np.int64),
                                    np.ones((1, 1), np.int8), np.zeros((1, 1)), 0.0, 2e-4, lo, hi,
                                    (False,) * 3, 1e-3)
    rows = np.repeat(np.arange(n), np.diff(start))
    # 45 x 45 x 9 cells of about 0.2 spheres, slabs of 45 x 9 cells with a Morton curve in
    # each: most partners sit in the same or an adjacent cell a few ranks on, the rest a slab
    # (about 80 ranks) on; in the order the spheres were added, partners would be ~n / 3
    # apart in id
    gap = nbr - rows
    assert np.median(gap) < 0.002 * n
    assert np.percentile(gap, 90) < 0.05 * n
    assert np.median(np.abs(order[nbr] - order[rows])) > 0.2 * n


def test_immobile_pairs_left_out(rng):
    x = np.array([[0, 0, 0], [1.5e-3, 0, 0], [3e-3, 0, 0]], float)
    r = np.full(3, 1e-3)
    immobile = np.array([True, True, False])
    start, nbr, code, order = build(x, r, immobile, np.full(3, -1), np.zeros(3, np.int64),
                                    np.ones((1, 1), np.int8), np.zeros((1, 1)), 0.0, 1e-4, (-0.01,) * 3,
                                    (0.01,) * 3, (False,) * 3, 1e-3)
    pairs = {tuple(sorted((int(order[s]), int(order[nbr[k]])))) for s in range(3)
             for k in range(start[s], start[s + 1])}
    assert pairs == {(1, 2)}


def test_chunks_balance_pairs():
    start = np.concatenate([[0], np.cumsum(np.r_[np.full(100, 10), np.full(100, 1)])])
    b = chunk_bounds(start, 2)
    counts = [start[b[t + 1]] - start[b[t]] for t in range(2)]
    assert b[0] == 0 and b[-1] == 200 and abs(counts[0] - counts[1]) <= 10
