"""The scene sampler joins states and virtual targets by stamp, whichever stream comes first."""

from __future__ import annotations

from auv_common.config import paper_config
from auv_common.paths import path_from_config
from auv_live.scene import SceneSampler

DT_NS = 10_000_000  # the paper scenario's 100 Hz


def _sampler(pending_max: int = 1000) -> SceneSampler:
    cfg = paper_config()
    return SceneSampler(path_from_config(cfg), 20.0, cfg["guidance.delta_z"],
                        cfg["guidance.U_d"], pending_max)


def _state(k: int) -> tuple[float, ...]:
    return (2.0 + 0.015 * k, 11.0, 0.0, 1.5, 0.0, 0.0)


def _target(k: int) -> tuple[float, float, float]:
    s = 2.0 + 0.015 * k
    return s, s, 10.0


def test_a_target_stream_that_starts_late_still_samples_from_stamp_zero():
    """docs/reliability.md #33: 300 states, then their 300 targets (the guidance writer
    matched 2.4 s of the run later than the sim's): samples every 50 ms from stamp 0. With
    the old cap of 64 held stamps the first 2.5 s were lost."""
    sampler = _sampler()
    assert all(sampler.add_state(k * DT_NS, _state(k)) is None for k in range(300))
    scenes = [k * DT_NS for k in range(300)
              if sampler.add_target(k * DT_NS, *_target(k)) is not None]
    assert scenes == list(range(0, 300 * DT_NS, 50_000_000))


def test_in_step_streams_sample_at_the_rate_and_hold_nothing():
    sampler = _sampler()
    got = []
    for k in range(100):
        sampler.add_state(k * DT_NS, _state(k))
        if sampler.add_target(k * DT_NS, *_target(k)) is not None:
            got.append(k * DT_NS)
    assert got == list(range(0, 100 * DT_NS, 50_000_000))
    assert len(sampler.states) + len(sampler.targets) <= 2


def test_a_partner_that_never_comes_is_forgotten_beyond_the_history():
    """Targets never come (no guidance): the held states stay within the writers' history."""
    sampler = _sampler(pending_max=50)
    for k in range(500):
        sampler.add_state(k * DT_NS, _state(k))
        assert len(sampler.states) <= 51


def test_a_mission_is_sampled_on_from_the_stamp_the_guidance_took_it():
    """follow(mission, T): samples of stamps before T keep the run's path (the aim point on
    its tangent), from T on the mission's; a new run (stamps start over) is back on its own."""
    from auv_common.paths import WaypointPath
    from auv_live.scene import scene_of

    sampler = _sampler()
    run_path = sampler.path
    mission = WaypointPath([0.0, 20.0, 40.0], [11.0, 11.0, 20.0], 10.0)
    t_switch = 20 * DT_NS  # a sample stamp (every 5 steps at 20 Hz)
    sampler.follow(mission, t_switch)
    on = {}
    for k in range(40):
        sampler.add_state(k * DT_NS, _state(k))
        scene = sampler.add_target(k * DT_NS, *_target(k))
        if scene is not None:
            on[k] = scene
    assert sorted(on) == list(range(0, 40, 5))
    cfg = paper_config()
    for k, scene in on.items():
        path = mission if k * DT_NS >= t_switch else run_path
        other = run_path if path is mission else mission
        want = scene_of(path, _state(k), *_target(k), cfg["guidance.delta_z"], cfg["guidance.U_d"])
        assert scene == want, k
        assert scene_of(other, _state(k), *_target(k), cfg["guidance.delta_z"],
                        cfg["guidance.U_d"]) != want  # the tangent tells the paths apart
    assert sampler.path is mission
    sampler.add_state(0, _state(0))  # the sim started again
    assert sampler.path is run_path and sampler.switch is None
