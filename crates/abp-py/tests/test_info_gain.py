"""Information-gain sessions: the action choice equals a numpy re-derivation (held-out
predictor rows and the expected entropy), the tapper session repeats itself, and the
predictor needs a training split."""

import numpy as np
import pytest

import abp
from conftest import IDS, LOCATION, N_X
from test_session import replay_tapper, taps_at

BINS = 10


def held_out_rows(dataset):
    """Two-fold rows of the training split: a contact's rank within its class (even / odd)
    picks its fold; each contact is scored by the model fitted on the other fold."""
    taps, labels = dataset.train_taps, dataset.train_labels
    classes = labels[:, 0] * len(IDS) + labels[:, 1]
    fold = np.zeros(len(taps), dtype=int)
    for c in np.unique(classes):
        where = np.flatnonzero(classes == c)
        fold[where] = np.arange(len(where)) % 2
    rows = np.zeros((len(taps), dataset.n_classes))
    for f in (0, 1):
        fit, score = fold == f, fold != f
        part = abp.Dataset.from_arrays(taps[fit], labels[fit], taps[fit], labels[fit],
                                       location=LOCATION, identity=IDS, name="fold")
        rows[score] = abp.HistogramModel.fit(part, bins=BINS).log_likelihood_matrix(taps[score])
    return rows


def entropy(p):
    p = p[p > 0]
    return -(p * np.log(p)).sum()


def expected_entropy(belief, predictor, action):
    """E_a = sum_i P(i) mean_k H(P * row_{a,i,k}) with exact hypotheses."""
    total = 0.0
    for i, p in enumerate(belief):
        if p == 0:
            continue
        hs = []
        for row in predictor[(action, i)]:
            post = belief * row
            hs.append(entropy(post / post.sum()))
        total += p * np.mean(hs)
    return total


def test_info_gain_actions_choose_the_numpy_argmin(noisy):
    n_id = len(IDS)
    rows = held_out_rows(noisy)
    predictor = {}
    for t, (a, i) in enumerate(noisy.train_labels):
        obj = rows[t, a * n_id:(a + 1) * n_id]
        predictor.setdefault((a, i), []).append(np.exp(obj - obj.max()))
    model = abp.HistogramModel.fit(noisy, bins=BINS)
    session = abp.Session(noisy, policy="info_gain_actions", theta_id=0.999, initial=[1],
                          max_hypotheses=n_id, mass_fraction=1.0, bins=BINS, max_contacts=12)
    belief = np.full(n_id, 1.0 / n_id)
    chosen, k = [], 0
    while session.next_action is not None:
        action = session.next_action
        if k > 0:  # after the initial exploration
            scores = [expected_entropy(belief, predictor, a) for a in range(N_X)]
            best = min(scores)
            # Ties (to rounding) may go either way; otherwise the argmin.
            assert scores[action] <= best + 1e-9, (k, action, scores)
        chosen.append(action)
        tap = taps_at(noisy, action, 1)[k % 3]
        step = session.observe(tap)
        obj = model.log_likelihood(tap)[action * n_id:(action + 1) * n_id]
        belief = belief * np.exp(obj - obj.max())
        belief /= belief.sum()
        np.testing.assert_allclose(step["identity_marginal"], belief, rtol=1e-9)
        k += 1
    assert chosen[0] == 1 and len(chosen) >= 2


def test_info_gain_tapper_session_moves_repeats_and_decides(noisy):
    model = abp.HistogramModel.fit(noisy, bins=BINS)
    session = abp.Session(model, policy="info_gain", theta_id=[0.9, 0.999], stride=1,
                          train=noisy, seed=4, max_contacts=20)
    assert session.kind == "tapper"
    first = replay_tapper(session, noisy, start=0, identity=1)
    assert first[-1]["done"] and first[-1]["decisions"]
    for s in first:
        assert s["identity_marginal"].sum() == pytest.approx(1.0, abs=1e-12)
    session.reset()
    again = replay_tapper(session, noisy, start=0, identity=1)
    assert [(s["next_move"], s["decisions"]) for s in again] == [
        (s["next_move"], s["decisions"]) for s in first
    ]
    # A Dataset trains the same model and uses the same training split.
    from_data = abp.Session(noisy, policy="info_gain", theta_id=[0.9, 0.999], stride=1,
                            seed=4, max_contacts=20, bins=BINS)
    same = replay_tapper(from_data, noisy, start=0, identity=1)
    assert [(s["next_move"], s["decisions"]) for s in same] == [
        (s["next_move"], s["decisions"]) for s in first
    ]


def test_info_gain_errors(model, dataset):
    with pytest.raises(abp.AbpError, match="training split"):
        abp.Session(model, policy="info_gain", theta_id=0.9)
    with pytest.raises(abp.AbpError, match="train"):
        abp.Session(model, policy="info_gain", theta_id=0.9, train="data")
    with pytest.raises(abp.AbpError, match="stride"):
        abp.Session(model, policy="info_gain", theta_id=0.9, train=dataset, stride=0)
    with pytest.raises(abp.AbpError, match="max_hypotheses"):
        abp.Session(model, policy="info_gain", theta_id=0.9, train=dataset, max_hypotheses=0)
    with pytest.raises(abp.AbpError, match="mass_fraction"):
        abp.Session(dataset, policy="info_gain_actions", theta_id=0.9, mass_fraction=1.5, bins=BINS)
    with pytest.raises(abp.AbpError, match="initial"):
        abp.Session(dataset, policy="info_gain_actions", theta_id=0.9, initial=[N_X], bins=BINS)
