"""abp.Session: both shapes of the online session, seeds, and every error an AbpError."""

import numpy as np
import pytest

import abp
from conftest import IDS, N_X


def taps_at(dataset, location, identity):
    labels = dataset.test_labels
    rows = np.flatnonzero((labels[:, 0] == location) & (labels[:, 1] == identity))
    return dataset.test_taps[rows]


def replay_tapper(session, dataset, start, identity, max_steps=50):
    """Replays test taps: the sensor starts at `start` and executes every requested move."""
    location, steps, moved = start, [], None
    for k in range(max_steps):
        taps = taps_at(dataset, location, identity)
        step = session.observe(taps[k % len(taps)], moved=moved)
        steps.append(step)
        if step["done"]:
            break
        moved = None
        if step["next_move"] is not None:
            target = min(max(location + step["next_move"][0], 0), N_X - 1)
            moved = [target - location]
            location = target
    return steps


def test_passive_session_decides_like_the_belief_rule(dataset, model):
    """Passive: the decisions are the stop rule on the Bayes belief, contact by contact."""
    session = abp.Session(model, policy="passive", theta_id=[0.6, 0.99], max_contacts=30)
    assert session.kind == "tapper"
    belief = abp.Belief.uniform(model)
    taps = taps_at(dataset, 2, 1)
    decided = set()
    for k in range(30):
        tap = taps[k % len(taps)]
        step = session.observe(tap)
        belief.update_log(model.log_likelihood(tap))
        np.testing.assert_allclose(step["identity_marginal"], belief.identity_marginal(), rtol=1e-12)
        np.testing.assert_allclose(step["location_marginal"], belief.location_marginal(), rtol=1e-12)
        assert step["next_move"] is None and step["contacts"] == k + 1
        now = [t for t in (0.6, 0.99) if t not in decided and belief.stop(t) is not None]
        assert [d["threshold"] for d in step["decisions"] if not d["capped"]] == now
        for d in step["decisions"]:
            if not d["capped"]:
                assert d["identity"] == belief.stop(d["threshold"])
        decided.update(now)
        if step["done"]:
            break
    assert step["done"]
    assert step["decision"] == step["decisions"][-1]


def test_fixation_session_moves_to_the_fixation_point(noisy):
    dataset, model = noisy, abp.HistogramModel.fit(noisy, bins=10)
    session = abp.Session(model, policy="fixation", theta_id=0.999, fixation=[2.5], max_contacts=20)
    steps = replay_tapper(session, dataset, start=0, identity=1)
    assert any(s["next_move"] for s in steps)
    last = steps[-1]
    assert last["done"] and last["decisions"]
    assert last["map_identity"] == 1
    for s in steps:
        assert s["identity_marginal"].sum() == pytest.approx(1.0, abs=1e-12)
        assert np.isfinite(s["location_marginal"]).all()


def test_moves_must_be_reported(dataset, model):
    session = abp.Session(model, policy="fixation", theta_id=0.999, fixation=[4.5])
    taps = taps_at(dataset, 0, 0)
    step = session.observe(taps[0])
    assert step["next_move"] == [4]
    assert session.pending_move == [4]
    with pytest.raises(abp.AbpError, match="moved"):
        session.observe(taps[1])
    session.moved([3])  # the robot could only do 3
    with pytest.raises(abp.AbpError, match="no move was requested"):
        session.moved([1])
    session.observe(taps_at(dataset, 3, 0)[0])


def test_noise_sessions_repeat_with_their_seed(noisy):
    dataset, model = noisy, abp.HistogramModel.fit(noisy, bins=10)
    def run(seed):
        s = abp.Session(model, policy="fixation_noise", theta_id=0.999, sigma=1.0, seed=seed, max_contacts=15)
        return [(st["next_move"], st["contacts"]) for st in replay_tapper(s, dataset, 1, 0)]

    assert run(3) == run(3)
    session = abp.Session(model, policy="fixation_noise", theta_id=0.999, sigma=[1.0], seed=3, max_contacts=15)
    first = [st["next_move"] for st in replay_tapper(session, dataset, 1, 0)]
    session.reset()
    assert [st["next_move"] for st in replay_tapper(session, dataset, 1, 0)] == first


def test_action_session(dataset):
    session = abp.Session(
        dataset, policy="random", theta_id=[0.9, 0.999], initial=[0, 4], seed=5, bins=10, min_contacts=3
    )
    assert session.kind == "action"
    actions = []
    while True:
        action = session.next_action
        actions.append(action)
        step = session.observe(taps_at(dataset, action, 1)[0])
        assert step["action"] == action
        assert step["identity_marginal"].shape == (len(IDS),)
        if step["done"]:
            break
        assert step["next_action"] == session.next_action
    assert actions[:2] == [0, 4] and len(actions) >= 3
    assert session.next_action is None
    with pytest.raises(abp.AbpError, match="done"):
        session.observe(taps_at(dataset, 0, 1)[0])
    session.reset()
    assert session.next_action == 0
    intrinsic = abp.Session(dataset, policy="intrinsic", theta_id=0.9, bins=10)
    assert intrinsic.next_action is not None


def test_session_errors(dataset, model):
    tap = dataset.test_taps[0]
    with pytest.raises(abp.AbpError, match="policy"):
        abp.Session(model, policy="wander", theta_id=0.9)
    with pytest.raises(abp.AbpError, match="theta_id"):
        abp.Session(model, policy="passive")
    with pytest.raises(abp.AbpError, match="theta_id"):
        abp.Session(model, policy="passive", theta_id=[0.9, 0.5])
    with pytest.raises(abp.AbpError, match="theta_id"):
        abp.Session(model, policy="passive", theta_id="high")
    with pytest.raises(abp.AbpError, match="max_contacts"):
        abp.Session(model, policy="passive", theta_id=0.9, max_contacts=0)
    with pytest.raises(abp.AbpError, match="fixation"):
        abp.Session(model, policy="fixation", theta_id=0.9, fixation=[99.0])
    with pytest.raises(abp.AbpError, match="sigma"):
        abp.Session(model, policy="fixation_noise", theta_id=0.9)
    with pytest.raises(abp.AbpError, match="does not read `sigma`"):
        abp.Session(model, policy="passive", theta_id=0.9, sigma=1.0)
    with pytest.raises(abp.AbpError, match="does not read `fixation`"):
        abp.Session(model, policy="info_gain", theta_id=0.9, fixation=[0.0])
    with pytest.raises(abp.AbpError, match="policy"):
        abp.Session(model, policy="random", theta_id=0.9)
    with pytest.raises(abp.AbpError, match="initial"):
        abp.Session(dataset, policy="random", theta_id=0.9, initial=[N_X])
    with pytest.raises(abp.AbpError, match="model"):
        abp.Session("not a model", policy="passive", theta_id=0.9)
    session = abp.Session(model, policy="passive", theta_id=0.999)
    with pytest.raises(abp.AbpError, match="tap"):
        session.observe(tap[:, :2])
    with pytest.raises(abp.AbpError, match="tap"):
        session.observe(np.full_like(tap, np.nan))
    with pytest.raises(abp.AbpError, match="row"):
        session.observe_log_likelihood(np.zeros(3))
    with pytest.raises(abp.AbpError, match="row"):
        session.observe_log_likelihood(np.full(model.n_classes, np.inf))
    assert session.contacts == 0
    session.observe_log_likelihood(model.log_likelihood(tap))
    assert session.contacts == 1
