"""StampedInputs: the controller's four inputs of one stamp, in any order of arrival."""

from itertools import permutations

from auv_common.inputs import (
    COMPLETE,
    DUPLICATE,
    PENDING,
    REPEAT,
    STALE,
    StampedInputs,
)

TOPICS = ("state", "los", "reference", "feedforward")
K = 10_000_000  # ns, stamp k


def new() -> StampedInputs:
    return StampedInputs(TOPICS, "state")


def test_the_first_state_of_a_stamp_is_the_one_computed_in_every_order():
    """A second, different state of stamp k (after the first: one writer keeps its order)
    never replaces the first, whichever of the guidance messages came before or after it.
    The bug this guards against: a stale state re-stamped k arriving while k's set was still
    gathered under load replaced the real one, and the law computed on it."""
    arrivals = [("state", "real"), ("state", "bogus"), ("los", "l"), ("reference", "r"),
                ("feedforward", "f")]
    orders = [o for o in permutations(arrivals) if o.index(arrivals[0]) < o.index(arrivals[1])]
    assert len(orders) == 60
    for order in orders:
        inp = new()
        kinds = [inp.offer(topic, K, msg) for topic, msg in order]
        done = [o for o in kinds if o.kind == COMPLETE]
        assert len(done) == 1, order
        assert done[0].parts == {"state": "real", "los": "l", "reference": "r",
                                 "feedforward": "f"}, order
        bogus = kinds[order.index(arrivals[1])]
        assert bogus.kind in (DUPLICATE, REPEAT), (order, bogus)
        assert bogus.kind != DUPLICATE or bogus.kept == "real"


def test_repeat_stale_and_pending():
    inp = new()
    assert [inp.offer(t, K, t).kind for t in TOPICS] == [PENDING] * 3 + [COMPLETE]
    assert inp.offer("state", K, "again").kind == REPEAT  # the sim re-published state k
    assert inp.offer("los", K, "late").kind == STALE  # a late copy of a done part
    assert inp.offer("state", K - 1, "old").kind == STALE
    assert inp.last_t_ns == K


def test_a_newer_complete_set_drops_older_unfinished_ones():
    inp = new()
    inp.offer("state", K, "s1")  # stamp k never completes (its guidance messages were lost)
    for t in TOPICS:
        last = inp.offer(t, 2 * K, t)
    assert last.kind == COMPLETE and inp.pending == {} and inp.last_t_ns == 2 * K
    assert inp.offer("los", K, "l1").kind == STALE
