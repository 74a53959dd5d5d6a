"""Fig. 7.8's criteria separate a condition from its baseline."""

from sim.analysis.report.fig7_8 import beyond, within
from sim.analysis.report.replicates import Spread


def test_beyond_needs_the_median_outside_the_baselines_range_and_most_replicates_past_its_median():
    base = Spread((10.0, 12.0, 14.0, 16.0, 18.0))  # median 14, range 10-18
    assert beyond(Spread((19.0, 20.0, 21.0, 22.0, 30.0)), base, above=True)
    assert not beyond(Spread((13.0, 17.0, 17.5, 30.0, 31.0)), base, above=True)  # median 17.5 inside the range
    assert not beyond(Spread((1.0, 2.0, 19.0, 20.0, 21.0)), base, above=True)  # only 3 of 5 past 14
    assert beyond(Spread((1.0, 2.0, 3.0, 4.0, 15.0)), base, above=False)
    # a criterion the baseline meets as strongly cannot separate: the baseline is not beyond itself
    assert not beyond(base, base, above=True) and not beyond(base, base, above=False)


def test_within_is_the_median_inside_the_baselines_range():
    base = Spread((1.0, 2.0, 3.0))
    assert within(Spread((2.5, 9.0, 0.0)), base) and not within(Spread((4.0, 5.0, 6.0)), base)
