"""abp.Belief: Bayes' rule, marginals, shift and the stop rule, checked against numpy."""

import numpy as np
import pytest

import abp


def test_uniform_prior(model):
    b = abp.Belief.uniform(model)
    np.testing.assert_allclose(b.probs, np.full(model.n_classes, 1 / model.n_classes))
    assert len(b) == model.n_classes == b.n_loc * b.n_id


def test_update_is_bayes_rule(dataset, model):
    b = abp.Belief.uniform(model)
    expected = np.full(model.n_classes, 1 / model.n_classes)
    for t in range(4):
        row = model.log_likelihood(dataset.test_taps[t])
        log_evidence = b.update_log(row)
        w = expected * np.exp(row - row.max())
        want_evidence = np.log(w.sum()) + row.max()
        expected = w / w.sum()
        np.testing.assert_allclose(b.probs, expected, rtol=1e-9, atol=1e-15)
        assert log_evidence == pytest.approx(want_evidence, rel=1e-9)
        assert np.isfinite(b.probs).all() and b.probs.sum() == pytest.approx(1.0, abs=1e-12)
    joint = expected.reshape(b.n_loc, b.n_id)
    np.testing.assert_allclose(b.identity_marginal(), joint.sum(axis=0), rtol=1e-12)
    np.testing.assert_allclose(b.location_marginal(), joint.sum(axis=1), rtol=1e-12)
    assert b.map_identity() == int(np.argmax(joint.sum(axis=0)))
    assert b.map_location() == int(np.argmax(joint.sum(axis=1)))


def test_stop_rule(dataset, model):
    b = abp.Belief.uniform(model)
    b.update_log(model.log_likelihood(dataset.test_taps[0]))
    top = b.identity_marginal().max()
    assert b.stop(top - 1e-9) == int(np.argmax(b.identity_marginal()))
    assert b.stop(top) is None
    with pytest.raises(abp.AbpError, match="theta_id"):
        b.stop(float("nan"))


def test_shift_moves_mass_with_the_sensor(model):
    b = abp.Belief.uniform(model)
    row = np.full(model.n_classes, -50.0)
    row[0 * model.n_id + 1] = 0.0  # nearly all mass on location 0, identity 1
    b.update_log(row)
    b.shift([2])
    assert b.map_location() == 2 and b.map_identity() == 1
    assert b.probs.sum() == pytest.approx(1.0, abs=1e-12)
    b.reset()
    np.testing.assert_allclose(b.probs, 1 / model.n_classes)


def test_errors_leave_the_belief_unchanged(model):
    b = abp.Belief.uniform(model)
    before = b.probs.copy()
    with pytest.raises(abp.AbpError, match="entries"):
        b.update_log(np.zeros(model.n_classes + 1))
    with pytest.raises(abp.AbpError, match="finite"):
        b.update_log(np.full(model.n_classes, np.nan))
    with pytest.raises(abp.AbpError, match="axes"):
        b.shift([1, 1])
    with pytest.raises(abp.AbpError, match="move"):
        b.shift([0] * 9)
    np.testing.assert_array_equal(b.probs, before)
