"""The packed step format round-trips the evaluation's blocks and active rows."""

import numpy as np

from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.packed import LOWER, UPPER, pack, unpack
from tasks import Side


def test_pack_unpack_round_trip() -> None:
    rng = np.random.default_rng(0)
    equality = [
        None,
        (rng.normal(size=(6, 13)), rng.normal(size=6)),
        (rng.normal(size=(3, 13)), rng.normal(size=3)),
    ]
    active = [
        ActiveRow(0, "a", rng.normal(size=13), 0.3, Side.UPPER),
        ActiveRow(2, "b", rng.normal(size=13), -0.1, Side.LOWER),
    ]
    step = pack(equality, active, 13)
    assert step.eq_start.tolist() == [0, 0, 6, 9]
    assert step.sides.tolist() == [UPPER, LOWER]
    blocks, rows = unpack(step, ["a", "b"])
    assert blocks[0] is None
    for got, want in zip(blocks[1:], equality[1:]):
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    for got, want in zip(rows, active):
        assert (got.level, got.name, got.rate, got.side) == (want.level, want.name, want.rate, want.side)
        assert np.array_equal(got.row, want.row)


def test_pack_without_rows() -> None:
    step = pack([None, None], [], 7)
    assert step.A.shape == (0, 7) and step.rows.shape == (0, 7) and step.n_levels == 2
    assert unpack(step) == ([None, None], [])
