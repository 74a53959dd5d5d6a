"""The exploration of the beetle's structural readings and the self-contacts of its 1.2 Hz walk,
written out (the walks and the signatures are :mod:`sim.analysis.report.exploration`'s)."""

from __future__ import annotations

from sim.analysis.report import exploration as ex
from sim.tools.report_format import _row

NA = "n/a"


def _combo(c: dict) -> str:
    return ", ".join(f"{v}" for v in c.values())


def _text(w, key: str, digits: int = 2) -> str:
    if w is None:
        return "refused"
    if any(key not in r for r in w.records):
        return NA
    return w[key].text(digits)


def _shares(shares) -> str:
    """The budget's terms by median share, largest first ("n/a" without a budget)."""
    if not shares:
        return NA
    order = sorted(shares, key=lambda k: -(shares[k].median if shares[k].finite else -1.0))
    return ", ".join(f"{k} {shares[k].median:.2f}" for k in order)


def exploration_section(x: ex.Exploration) -> list[str]:
    n_sig = len([s for s in ex.SIGNATURES if s.point in x.points])
    L = ["### Exploration: every combination of the structural readings at Fig. 7.6's telling points", "",
         f"The readings and their choices as declared (docs/model.md 7q): "
         + "; ".join(f"`{k}` = {', '.join(map(str, v))}" for k, v in x.axes.items())
         + f". {len(x.combos)} combinations × {len(x.points)} points (f [Hz], S_mass) × {x.replicates} replicates, "
           "flat ground, the other parameters at their defaults; walk lengths "
         + ", ".join(f"{pt[0]:g} Hz: {t:g} s ({pt[0] * max(t - 2.0, 0.0):.1f} strides after the first 2 s)"
                     for pt, t in x.durations.items())
         + ". Each point carries one of the thesis's statements (its signature); a combination shows it when "
           "the median and every replicate pass. The torque budget: each term's share of the right hind CFe's "
           f"torque RMS (`torque_budget_share[\"{ex.BUDGET_JOINT}\"]`, median over the replicates), the largest "
           "first. This table picks nothing: the defaults are the rule's (docs/model.md 7q).", "",
         _row(["signature", "at (f [Hz], S_mass)", "thesis"]), _row(["---"] * 3)]
    L += [_row([s.says, f"({s.point[0]:g}, {s.point[1]:g})", s.quote]) for s in ex.SIGNATURES if s.point in x.points]
    L += ["", _row(["readings (" + ", ".join(x.axes) + ")", "point", "d_fwd [cm]", "ε_CFe [deg]", "P2P ratio",
                    "largest tilt [deg]", "tripod index", "signature", "torque budget shares, R3 CFe",
                    "carries the load"]), _row(["---"] * 10)]
    sig = {s.point: s for s in ex.SIGNATURES}
    for i, c in enumerate(x.combos):
        for pt in x.points:
            w = x.walks[(i, pt)]
            shares = ex.budget_shares(w)
            met = "refused" if w is None else ("yes" if sig[pt].test(w) else "no")
            L.append(_row([_combo(c), f"({pt[0]:g}, {pt[1]:g})", _text(w, "forward_distance_cm", 1),
                           _text(w, "cfe_rmse_deg"), _text(w, "p2p_ratio"), _text(w, "max_tilt_deg", 0),
                           _text(w, "tripod_index"), met, _shares(shares), ex.leading_term(shares)]))
    shown = [len(x.shows(i)) for i in range(len(x.combos))]
    best = max(shown) if shown else 0
    L += ["", _row(["readings", f"signatures shown (of {n_sig})", "which"]), _row(["---"] * 3)]
    L += [_row([_combo(c), str(k), "; ".join(s.says for s in x.shows(i)) or "none"])
          for i, (c, k) in enumerate(zip(x.combos, shown))]
    tops = [_combo(c) for c, k in zip(x.combos, shown) if k == best]
    if not best:
        summary = f"No combination shows any of the {n_sig} signatures."
    else:
        summary = (f"No combination shows all {n_sig} signatures; the most, {best}, under: " if best < n_sig else
                   f"All {n_sig} signatures under: ") + "; ".join(tops) + "."
    L += ["", summary + " Which readings the thesis used is not decided by this table.", ""]
    return L


def contacts_section(c: ex.Contacts) -> list[str]:
    choices = list(c.walks)
    L = [f"### Self-contacts of the 1.2 Hz walk under each `{ex.EXCLUSIONS}` reading", "",
         f"Flat ground, {c.duration:g} s, the other readings at their defaults (and beside them under each other "
         f"`{ex.POSTURE}`); per pair of geoms, the fraction of "
         "the steady walk (after the first 2 s) they touch, median (range) over the replicates (`self_contacts`); "
         "the whole body's `self_contact_fraction` first.", "",
         _row(["pair", "kind"] + [f"`{ch}`" for ch in choices]), _row(["---"] * (2 + len(choices)))]
    fr = {ch: c.fraction(ch) for ch in choices}
    L.append(_row(["any self-contact (`self_contact_fraction`)", ""]
                  + [fr[ch].text(3) if fr[ch] is not None else NA for ch in choices]))
    pairs = {ch: c.pairs(ch) for ch in choices}
    keys = dict.fromkeys(k for ch in choices for k in (pairs[ch] or {}))

    def top(k):
        return max((pairs[ch][k].median for ch in choices if pairs[ch] and k in pairs[ch]), default=0.0)

    for k in sorted(keys, key=lambda k: -top(k)):
        L.append(_row([k.replace("|", " – "), ex.pair_kind(k)]
                      + [(pairs[ch][k].text(3) if k in pairs[ch] else "0") if pairs[ch] is not None else NA
                         for ch in choices]))
    if not keys:
        L.append(_row(["(no pair recorded)", ""] + [NA if pairs[ch] is None else "none" for ch in choices]))
    return L + [""]
