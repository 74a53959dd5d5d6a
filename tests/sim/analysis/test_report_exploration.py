"""The exploration of the beetle's readings takes its readings and choices from their
declarations, shows "n/a" for a metric a record lacks, and judges each signature on the
replicates; its rendering on synthetic walks (no simulation)."""

import dataclasses

from sim.analysis.report import exploration as ex
from sim.analysis.report.readings import BEETLE_READINGS
from sim.analysis.report.replicates import Walks
from sim.bodies import beetle
from sim.tools.exploration_report import contacts_section, exploration_section


def test_the_axes_are_the_declared_readings_with_their_declared_choices():
    infos = beetle.parameter_infos()
    ax = ex.axes()
    for name, _, _ in BEETLE_READINGS:
        if infos[name].choices:
            assert ax[name] == tuple(infos[name].choices)
        else:
            assert name not in ax  # a numeric reading (the standing height) is not a choice to combine
    n = 1
    for v in ax.values():
        n *= len(v)
    assert len(ex.combinations()) == n and len({tuple(c.items()) for c in ex.combinations()}) == n


def test_a_choice_added_to_a_declaration_is_explored(monkeypatch):
    infos = beetle.parameter_infos()
    more = {**infos, "mass_scaling": dataclasses.replace(infos["mass_scaling"],
                                                         choices=(*infos["mass_scaling"].choices, "a_fourth_reading"))}
    monkeypatch.setattr(beetle, "parameter_infos", lambda: more)
    combos = ex.combinations()
    assert sum(c["mass_scaling"] == "a_fourth_reading" for c in combos) == len(combos) // len(more["mass_scaling"].choices)


def test_the_small_table_is_the_defaults_and_the_first_readings_other_choices():
    small = ex.combinations(small=True)
    assert small[0] == ex.defaults()
    first = next(iter(ex.axes()))
    assert {c[first] for c in small} == set(ex.axes()[first])
    assert all({k: v for k, v in c.items() if k != first} == {k: v for k, v in small[0].items() if k != first}
               for c in small)


def _rec(eps, p2p, tilt=10.0, **more):
    return {"cfe_rmse_deg": eps, "p2p_ratio": p2p, "max_tilt_deg": tilt, "forward_distance_cm": 5.0,
            "tripod_index": 0.95, **more}


def test_a_signature_needs_the_median_and_every_replicate():
    zero = next(s for s in ex.SIGNATURES if s.point == (0.1, 1.0))
    assert zero.test(Walks((_rec(0.4, 1.0), _rec(0.6, 1.0), _rec(0.9, 1.0))))
    assert not zero.test(Walks((_rec(0.4, 1.0), _rec(0.6, 1.0), _rec(1.5, 1.0))))
    accurate = ex.SIGNATURES[0]
    assert not accurate.test(Walks((_rec(2.0, 1.0, tilt=120.0),) * 3))  # on its back: not a walk that tracks


def test_the_budget_leading_term_and_na_without_a_budget():
    budget = {"R3_CFe": {"mtu": 0.2, "spring": 0.7, "damper": 0.1}}
    w = Walks(tuple(_rec(2.0, 1.0, torque_budget_share=budget) for _ in range(3)))
    assert ex.leading_term(ex.budget_shares(w)) == "spring"
    bare = Walks((_rec(2.0, 1.0),) * 3)
    assert ex.budget_shares(bare) is None and ex.leading_term(None) == "n/a"


def test_the_tables_render_from_synthetic_walks_with_na_where_a_key_is_missing():
    combos = ex.combinations(small=True)
    pts = ex.POINTS[:2]
    budget = {"R3_CFe": {"mtu": 0.6, "contact": 0.4}}
    walks = {(i, pt): Walks((_rec(2.0, 1.0, torque_budget_share=budget),) * 3 if i == 0 else (_rec(9.0, 0.5),) * 3)
             for i in range(len(combos)) for pt in pts}
    x = ex.Exploration(axes=ex.axes(), combos=tuple(combos), points=pts, walks=walks, replicates=3,
                       durations={pt: 10.0 for pt in pts})
    text = "\n".join(exploration_section(x))
    assert "mtu 0.60, contact 0.40 | mtu |" in text and "| no | n/a | n/a |" in text
    assert len(x.shows(0)) == 2 and x.shows(1) == []
    assert "All 2 signatures under: " + ", ".join(map(str, combos[0].values())) in text

    contacts = ex.Contacts(walks={"all_pairs": Walks((_rec(2.0, 1.0),) * 2),
                                  "contralateral": Walks((_rec(2.0, 1.0, self_contacts={"L1_tibia|R1_tibia": 0.2,
                                                                                        "thorax|L2_femur": 0.05},
                                                              self_contact_fraction=0.25),
                                                          _rec(2.0, 1.0, self_contacts={"L1_tibia|R1_tibia": 0.4},
                                                               self_contact_fraction=0.4)))}, duration=10.0)
    rows = "\n".join(contacts_section(contacts))
    assert "| L1_tibia – R1_tibia | leg-leg | n/a | 0.300 (0.200 to 0.400) |" in rows
    assert "| thorax – L2_femur | leg-body | n/a | 0.025 (0.000 to 0.050) |" in rows
