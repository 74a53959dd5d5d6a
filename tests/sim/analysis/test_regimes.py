"""Regime labels come from the map's own values by the documented criterion."""

import numpy as np

from sim.analysis import regimes


def test_classify_by_amplitude_relative_to_the_maximum():
    v = np.array([[100.0, 95.0, 50.0], [9.0, np.nan, 0.0]])
    ok = np.array([[True, True, True], [True, True, False]])
    assert regimes.classify(v, ok).tolist() == [[0, 0, 1], [2, -1, -1]]


def test_no_positive_maximum_gives_no_class():
    assert (regimes.classify(np.zeros((2, 2))) == -1).all()


def test_labels_sit_inside_their_own_region_of_a_synthetic_map():
    # Amplitude falls with y only above y = 10 (log axes): I below, II in a band, III on top.
    x = np.logspace(-1, 4, 30)
    y = np.logspace(-2, 2, 20)
    X, Y = np.meshgrid(x, y, indexing="ij")
    v = 60.0 / (1.0 + (Y / 10.0) ** 2)
    out = {lab.name: lab for lab in regimes.labels([("eta_a", x, "log"), ("eta_j", y, "log")], v)}
    assert set(out) == {"I", "II", "III"}
    cls = regimes.classify(v)
    for k, name in enumerate(regimes.NAMES):
        i = int(np.argmin(abs(x - out[name].at["eta_a"])))
        j = int(np.argmin(abs(y - out[name].at["eta_j"])))
        assert cls[i, j] == k
    assert out["I"].at["eta_j"] < out["II"].at["eta_j"] < out["III"].at["eta_j"]
    assert sum(lab.cells for lab in out.values()) == v.size
    assert abs(sum(lab.fraction for lab in out.values()) - 1) < 1e-12


def test_a_class_without_cells_has_no_label():
    x, y = np.array([1.0, 2.0]), np.array([1.0, 2.0])
    out = regimes.labels([("a", x, "linear"), ("b", y, "linear")], np.full((2, 2), 5.0))
    assert [lab.name for lab in out] == ["I"]


def test_one_axis_maps_take_no_labels():
    assert regimes.labels([("a", np.arange(3.0), "linear")], np.arange(3.0)) == []
