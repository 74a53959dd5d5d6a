"""The report's section on the MuJoCo models' structural readings (docs/model.md 7q), rendered
from :mod:`sim.analysis.report.readings`."""

from __future__ import annotations

from sim.analysis.report import readings as rd
from sim.tools.report_format import _row

_METRICS = (("cfe_rmse_deg", "ε_CFe [deg]", 2), ("p2p_ratio", "P2P ratio", 2), ("max_tilt_deg", "tilt [deg]", 0),
            ("forward_distance_cm", "d_fwd [cm]", 1))


def _checks(checks) -> list[str]:
    return [_row(["claim", "thesis", "ours", "criterion", "verdict"]), _row(["---"] * 5)] + [
        _row([c.claim, c.thesis, c.ours, c.criterion, c.verdict]) for c in checks]


def _walk(s) -> str:
    if s is None:
        return "cannot stand (a leg does not reach the ground)"
    works, k = rd.upright(s)
    return f"tilt {s['max_tilt_deg'].text(0)}°, ε {s['cfe_rmse_deg'].text()}°, P2P {s['p2p_ratio'].text()}; " \
           f"{k} of {rd.REPLICATES} upright"


def rule_section(r: rd.Readings) -> list[str]:
    L = ["### The rule's steps (docs/model.md 7q)", "",
         "Locust joint: back within 1° of 90° 4 s after the activation fell below 0.01?", "",
         _row(["lengths", "1 spike: final angle", "5 spikes at 20 Hz: final angle", "works"]), _row(["---"] * 4)]
    for lr in r.locust:
        L.append(_row([lr.convention, f"{lr.final_deg['single_spike']:.2f}°",
                       f"{lr.final_deg['spikes_5_at_20hz']:.2f}°", "yes" if lr.works else "no"]))
    L += ["", f"Beetle: the 1.2 Hz flat walk ({r.duration:g} s, replicates 0-{rd.REPLICATES - 1}, median (range)), each "
              "reading's printed choice beside the other, with the choices kept before it and the later readings at the "
              "choices the rule started from:", "",
          _row(["reading", "printed choice", "its walk", "other", "its walk", "kept"]), _row(["---"] * 6)]
    for st in r.rule:
        L.append(_row([st.param, st.printed, _walk(st.printed_walk), st.other, _walk(st.other_walk), st.chosen]))
    return L + [""] + sets_section(r)


def sets_section(r: rd.Readings) -> list[str]:
    """The rule over whole sets (docs/model.md 7q): every candidate in the order of preference."""
    from sim.bodies.beetle import parameter_infos
    defaults = {n: parameter_infos()[n].default for n, _, _ in rd.BEETLE_READINGS}
    L = ["### The rule over whole sets (docs/model.md 7q)", "",
         f"Every combination of the readings walks the 1.2 Hz flat gait ({r.duration:g} s, replicates "
         f"0-{rd.REPLICATES - 1}, median (range)) with its length reading's tuned gains; the chosen set is the "
         "first that works, in this order (fewest non-printed choices first). A reading whose choices build the same "
         "model here keeps its printed choice.", "",
         _row(["not printed", "choices", "walk", "works"]), _row(["---"] * 4)]
    for st in r.sets:
        L.append(_row([", ".join(st.non_printed) or "none (the set as printed)",
                       ", ".join(f"{k} = {v}" for k, v in st.choices.items()), _walk(st.walk),
                       "yes" if st.works else "no"]))
    if r.chosen_set is None:
        L += ["", "No set works: the defaults stay as they were."]
    else:
        moved = [f"{k}: {defaults[k]} (default) against {v} (the rule)" for k, v in r.chosen_set.items()
                 if defaults[k] != v]
        L += ["", "Chosen: " + ", ".join(f"{k} = {v}" for k, v in r.chosen_set.items()) + ". "
              + ("The defaults are this set." if not moved else "**The defaults differ from it:** " + "; ".join(moved)
                 + ".")]
    return L + [""]


def region_section(r: rd.Readings) -> list[str]:
    L = ["### The region of interest and Fig. 7.6's failure corners under each set of readings", "",
         f"Flat ground, {r.duration:g} s (longer where a stride is slow: 3 steady strides, as in the Fig. 7.6 maps), "
         "median (range) over replicates 0-4. \"as printed\": " +
         ", ".join(f"{k} = {v}" for k, v in rd.AS_PRINTED.items()) + ".", "",
         _row(["readings", "(f [Hz], S_mass)", *[m[1] for m in _METRICS]]), _row(["---"] * (2 + len(_METRICS)))]
    for label, pts in r.region.items():
        for (f, s), p in zip(r.points, pts):
            cells = [p[k].text(d) if p is not None else "cannot stand" for k, _, d in _METRICS]
            L.append(_row([label, f"({f:g}, {s:g})", *cells]))
    return L + [""]


def tuning_section(r: rd.Readings) -> list[str]:
    L = ["### Fig. 7.4's ramps under each length reading (right hind leg, body fixed, α = 1)", "",
         _row(["lengths", "K_p (ThC/CFe/FeTi)", "joint", "overshoot [%]", "settling [s]", "settled error [deg]"]),
         _row(["---"] * 6)]
    for conv, (kp, row) in r.tuning.items():
        for j, resp in row.items():
            L.append(_row([conv, "/".join(f"{k:g}" for k in kp), j, f"{resp['overshoot_pct']:.1f}",
                           f"{resp['settle_s']:.3f}", f"{resp['error_deg']:+.2f}"]))
    return L + [""]


def lmin_section(r: rd.Readings) -> list[str]:
    L = ["### Table 5.5 over L_min/L_0 from 0, both length readings (locust joint)", "",
         _row(["lengths", "L_min/L_0", "1 spike θ_peak [deg]", "1 spike τ_relax [s]", "5 spikes θ_peak [deg]",
               "5 spikes τ_relax [s]"]), _row(["---"] * 6)]
    for conv, scan in r.locust_lmin.items():
        for v, m in scan:
            a, b = m["single_spike"], m["spikes_5_at_20hz"]
            L.append(_row([conv, f"{v:g}", f"{a['theta_peak']:.2f}", f"{a['tau_relax']:.4f}",
                           f"{b['theta_peak']:.2f}", f"{b['tau_relax']:.4f}"]))
    return L + [""]


def structural_readings_section(r: rd.Readings) -> list[str]:
    return (["## The MuJoCo models under their structural readings", "",
             "Each reading is a switch (docs/model.md 7q). The defaults follow the rule written there before this "
             "comparison; every beetle number is a median and range over 5 replicates.", ""]
            + _checks(rd.checks(r)) + [""] + tuning_section(r) + rule_section(r) + region_section(r) + lmin_section(r))
