"""What the thesis states about each of its maps, as data keyed by preset name.

Each claim carries the sentence it comes from (quoted from the thesis) and its section, so a
reader can check it; the dashboard draws claims as the thesis's layer, apart from our data.
Four kinds:

* :class:`Line` - a constant value of one parameter (e.g. the I -> II boundary at eta_j ~ 10);
* :class:`Region` - a box of parameter ranges (e.g. Fig. 7.6's region of interest);
* :class:`Contour` - a level of a metric that the thesis draws (e.g. epsilon = 3 deg);
* :class:`Point` - a representative parameter set (e.g. Fig. 6.5A's circles, Fig. 6.4's star).

Names are the registry's parameter and metric names (``sim.models``); a claim whose names are
not among a map's axes (or its metric) is simply not drawn on that map. :data:`FIGURES` also
gives each preset's figure, a one-line caption, and the regimes the thesis names on it (our
own labels for them come from :mod:`sim.analysis.regimes`). Presets without an entry have no
claims; :func:`figure_of` falls back to the preset title's prefix.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from sim.data import thesis


@dataclass(frozen=True, kw_only=True)
class Claim:
    """A statement of the thesis: ``label`` (short, for a legend), ``quote`` (the sentence it
    comes from, verbatim but for LaTeX markup) and ``section``; ``note``: what a reader of our
    map needs beside the quote (e.g. the thesis's symbol for one of our axes), or ""."""

    label: str
    quote: str
    section: str
    note: str = ""

    kind = "claim"

    def public(self) -> dict:
        return {"kind": self.kind, **dataclasses.asdict(self)}

    def names(self) -> set[str]:
        """The parameter names this claim needs among a map's axes."""
        return set()


@dataclass(frozen=True, kw_only=True)
class Line(Claim):
    """``param`` = ``value`` across the map."""

    param: str
    value: float
    kind = "line"

    def names(self) -> set[str]:
        return {self.param}


@dataclass(frozen=True, kw_only=True)
class Region(Claim):
    """A box: ``bounds[name] = (low, high)`` for each named parameter."""

    bounds: dict[str, tuple[float, float]]
    kind = "region"

    def names(self) -> set[str]:
        return set(self.bounds)


@dataclass(frozen=True, kw_only=True)
class Contour(Claim):
    """The ``level`` contour of ``metric`` (in the metric's unit)."""

    metric: str
    level: float
    kind = "contour"


@dataclass(frozen=True, kw_only=True)
class Point(Claim):
    """A representative parameter set ``at`` (name -> value)."""

    at: dict[str, float]
    kind = "point"

    def names(self) -> set[str]:
        return set(self.at)


@dataclass(frozen=True, kw_only=True)
class Regime:
    """A regime the thesis names on a figure: ``name`` (I, II, III) and what it means."""

    name: str
    meaning: str


@dataclass(frozen=True, kw_only=True)
class Figure:
    """A preset's thesis figure: ``figure`` ("Fig. 6.4B"), ``caption`` (one line), the
    ``claims`` drawn over it, the ``regimes`` it names (in order of falling amplitude) and the
    ``summary``: the metrics (by name) its text reads each cell by, for a table beside it.
    ``variant``: what tells this preset from the others of the same figure ("γ = 0.1"; "" when
    it is the figure's only one); ``note``: where our map shows another quantity than the
    thesis's figure, what and why ("" when it shows the same)."""

    figure: str
    caption: str
    claims: tuple[Claim, ...] = ()
    regimes: tuple[Regime, ...] = ()
    summary: tuple[str, ...] = ()
    variant: str = ""
    note: str = ""

    def public(self) -> dict:
        return {"figure": self.figure, "caption": self.caption, "claims": [c.public() for c in self.claims],
                "regimes": [dataclasses.asdict(r) for r in self.regimes], "summary": list(self.summary),
                "variant": self.variant, "note": self.note}


# ---------- the statements, each quoted once ----------

_SEC_622 = "sec. 6.2.2"
_SEC_722 = "sec. 7.2.2"
_SEC_723 = "sec. 7.2.3"

REGIMES_I_III = (
    Regime(name="I", meaning="the range is dominated by the active properties"),
    Regime(name="II", meaning="maintaining the range requires a balance between active and passive components"),
    Regime(name="III", meaning="insufficient active stiffness suppresses the range almost entirely"),
)

I_II_BOUNDARY = Line(
    label="I → II boundary, η_j ≈ 10", param="eta_j", value=thesis.I_II_BOUNDARY_ETA_J,
    section="sec. 7.2.2 (Fig. 7.3A, adapted from Fig. 6.4)",
    quote="Under sinusoidal activation, the transition from Regime I to Regime II occurred at an approximately "
          "constant passive stiffness-to-damping ratio (η_j ≈ 10), resulting in an almost horizontal transition "
          "boundary (see dark blue dotted line in Fig. 7.3A).")

#: Sec. 6.2.2 writes eta_p for the passive stiffness-to-damping ratio that Fig. 6.4's axis (and
#: ours) calls eta_j (sim.data.thesis.FIG6_4_STAR reads the star's eta_p = 1 as eta_j = 1).
ETA_P_IS_ETA_J = "The thesis writes η_p here for the passive ratio that the axis (ours and Fig. 6.4's) calls η_j."

STAR = Point(
    label="Fig. 6.4 star", at=dict(thesis.FIG6_4_STAR), section=_SEC_622, note=ETA_P_IS_ETA_J,
    quote="The point η_a = 1000, η_p = 1, and f̂ = 1 is represented with a yellow star.")

_CIRCLES_QUOTE = ("A strongly active-driven response characteristic of regime I is illustrated for η_a = 100 and "
                  "η_p = 0.1 (see green circle). Regime II, corresponding to balanced active-passive dynamics, is "
                  "represented by η_a = 100 and η_p = 10 (see magenta circle). Finally, a heavily attenuated "
                  "response characteristic of regime III is shown for η_a = 1 and η_p = 10 (see red circle).")


def _circle(regime: str) -> dict[str, float]:
    a, j = thesis.FIG6_5_CIRCLES[regime]
    return {"eta_a": a, "eta_j": j}


CIRCLES = (
    Point(label="regime I circle", note=ETA_P_IS_ETA_J, at=_circle("I"), section="sec. 6.2.2 (Fig. 6.5A)",
          quote=_CIRCLES_QUOTE),
    Point(label="regime II circle", note=ETA_P_IS_ETA_J, at=_circle("II"), section="sec. 6.2.2 (Fig. 6.5A)",
          quote=_CIRCLES_QUOTE),
    Point(label="regime III circle", note=ETA_P_IS_ETA_J, at=_circle("III"), section="sec. 6.2.2 (Fig. 6.5A)",
          quote=_CIRCLES_QUOTE),
)

CONTOUR_17 = Contour(
    label="17° contour", metric="feti_p2p_deg", level=thesis.FETI_P2P_CONTOUR_DEG, section=_SEC_722,
    quote="In Fig. 7.3B–D, we overlay a white dotted contour line corresponding to a peak-to-peak FeTi joint "
          "amplitude of 17°, approximately matching the joint excursion reported in [108].")

CONTOUR_17_NONDIM = dataclasses.replace(CONTOUR_17, metric="theta_p2p")

_DEFAULTS_QUOTE = ("Notably, the default parameter set lies close to the transition boundary between Regime I and "
                   "Regime II, and slightly within Regime II across both the nondimensional and physics-based "
                   "simulations, despite differences in model formulation and absolute joint amplitudes. [...] For "
                   "the nondimensional model driven by optimised dung beetle activation profiles (Fig. 7.3B), the "
                   "default values are η_a = 500, η_j = 5, whereas for the physics-based framework (Fig. 7.3C–D) the "
                   "default values are η_a = 100, η_j = 5.")
DEFAULT_7_3B = Point(label="default parameter set (cross)", at=dict(zip(("eta_a", "eta_j"), thesis.FIG7_3_DEFAULTS["B"])),
                     section=_SEC_722,
                     quote=_DEFAULTS_QUOTE)
DEFAULT_7_3CD = Point(label="default parameter set (cross)", at=dict(zip(("feti_eta_a", "feti_eta_j"), thesis.FIG7_3_DEFAULTS["C"])),
                      section=_SEC_722, quote=_DEFAULTS_QUOTE)
EPSILON_3 = Contour(
    label="ε = 3° contour", metric="cfe_rmse_deg", level=thesis.CFE_RMSE_CONTOUR_DEG, section=_SEC_723,
    quote="To highlight the transition between accurate and degraded tracking, a contour line at RMSE(ε) = 3° "
          "is included (white dashed line).")

P2P_1 = Contour(
    label="P2P/P2P_target = 1 contour", metric="p2p_ratio", level=1.0, section=_SEC_723,
    quote="In this contour plot, we include a black dashed line at P2P/P2P_target = 1 to indicate full "
          "reproduction of the target amplitude.")

REGION_OF_INTEREST = Region(
    label="region of interest", bounds={"f_hz": thesis.ROI_F_HZ, "S_mass": thesis.ROI_S_MASS}, section=_SEC_723,
    quote="This region of interest occurs at the intersection roughly between f = 0.8–2 Hz and S_mass = 1–10 "
          "(indicated by cyan dashed lines in Fig. 7.6C and D).")

BLUE_CROSS = Point(
    label="stable run (blue cross)", at=dict(thesis.FIG7_6_BLUE_CROSS), section=_SEC_723,
    quote="Simulations outside the region of interest show increasingly erratic and curved trajectories as "
          "frequency rises or load increases, whereas the simulation marked by the blue cross (f = 1 Hz and "
          "S_mass = 1) exhibits a stable locomotor path.")

FIG59_CROSSES = (
    Point(label="green cross", at=dict(zip(("kappa_pass", "beta_pass"), thesis.FIG5_9_CROSSES["green"])),
          section="sec. 5.3.3",
          quote="However, the motion generated with values of κ_pass = 2.0, β_pass = 0.1 (green cross) exhibit "
                "slightly faster extension and flexion phases than the trajectory with κ_pass = 0.001, "
                "β_pass = 0.29 (red cross)."),
    Point(label="red cross (adopted)", at=dict(zip(("kappa_pass", "beta_pass"), thesis.FIG5_9_CROSSES["red"])),
          section="sec. 5.3.3",
          quote="For subsequent analysis in this section, we adopt κ_pass = 0.001, β_pass = 0.29, as this "
                "parameter set yields the lowest RMSE."),
)


#: What the chapter 5 maps show instead of the thesis's: Figs. 5.5, 5.8 and 5.9 map the RMSE
#: (eq. 5.1) against recorded FeTi traces (sec. 5.3), which are not public.
PEAK_NOT_RMSE = ("Our map shows the peak angle θ_peak and not the RMSE: the thesis maps the RMSE against recorded "
                 "traces, which are not public; upload a trace of your own (CSV: time [s], angle [deg]; POST /api/traces, or "
                 "python -m sim sweep --trace) for the RMSE map.")

#: Sec. 7.2.3 reads each Fig. 7.8 condition by whether it traverses (forward distance), how
#: far it turns ("progressively tilt away from the forward direction", "lateral drift"), whether
#: the tripod is "somewhat preserved" and how it tilts.
FIG7_8_SUMMARY = ("forward_distance_cm", "heading_drift_deg", "tripod_index", "max_tilt_deg")


def _build() -> dict[str, Figure]:
    f: dict[str, Figure] = {}
    for g in ("0.1", "1", "100"):
        f[f"fig6_2_gamma{g}"] = Figure(figure="Fig. 6.2", variant=f"γ = {g}",
                                       caption=f"Passive flexion from 140°: relaxation time over η_j × Ĵ (γ = {g})")
        f[f"fig6_3_gamma{g}"] = Figure(figure="Fig. 6.3", variant=f"γ = {g}",
                                       caption=f"Passive extension from 40°: relaxation time over η_j × Ĵ (γ = {g})")
    f["fig6_4B"] = Figure(figure="Fig. 6.4B", caption="Symmetric actuation: joint amplitude over η_a × η_j, the "
                                                       "three dynamical regimes",
                          claims=(I_II_BOUNDARY, STAR), regimes=REGIMES_I_III)
    f["fig6_4C"] = Figure(figure="Fig. 6.4C", caption="Symmetric actuation: joint amplitude over η_a × f̂",
                          claims=(STAR,), regimes=REGIMES_I_III)
    f["fig6_4D"] = Figure(figure="Fig. 6.4D", caption="Symmetric actuation: joint amplitude over η_j × f̂",
                          claims=(STAR,))
    f["fig6_5_mu_c5"] = Figure(figure="Fig. 6.5A", caption="Active-to-passive ratio μ_c = 5: joint amplitude over "
                                                           "η_a × η_j, with the representative circles",
                               claims=CIRCLES, regimes=REGIMES_I_III, variant="μ_c = 5")
    for mu_c, panel in (("0.5", "B"), ("50", "C")):
        f[f"fig6_5_mu_c{mu_c}"] = Figure(figure=f"Fig. 6.5{panel}",
                                         caption=f"Active-to-passive ratio μ_c = {mu_c}: joint amplitude over η_a × η_j",
                                         regimes=REGIMES_I_III, variant=f"μ_c = {mu_c}")
    for g in ("1", "100"):
        f[f"fig6_6A_gamma{g}"] = Figure(figure="Fig. 6.6A", variant=f"γ = {g}",
                                        caption=f"Asymmetric actuation: joint amplitude over μ_m × f̂ (γ = {g})")
        f[f"fig6_6B_gamma{g}"] = Figure(figure="Fig. 6.6B", variant=f"γ = {g}",
                                        caption=f"Asymmetric actuation: joint amplitude over μ_m × η_j (γ = {g})")
    f["fig5_5"] = Figure(figure="Fig. 5.5", caption="Locust FeTi joint, 3 ms pulse: peak angle over passive "
                                                     "stiffness × damping", note=PEAK_NOT_RMSE)
    f["fig5_9"] = Figure(figure="Fig. 5.9", caption="Locust FeTi joint with activation dynamics: peak angle over "
                                                     "passive stiffness × damping", claims=FIG59_CROSSES,
                         note=PEAK_NOT_RMSE)
    for C_a in ("175", "210", "250"):
        f[f"fig5_8_Ca{C_a}"] = Figure(figure="Fig. 5.8", caption=f"Activation parameters: peak angle over τ_s × g_u "
                                                                 f"(C_a = {C_a})", variant=f"C_a = {C_a}",
                                      note=PEAK_NOT_RMSE)
    f["fig7_3A"] = Figure(figure="Fig. 7.3A", caption="Nondimensional antagonistic joint under sinusoidal "
                                                       "activation: amplitude over η_a × η_j, Regimes I-III "
                                                       "(adopted from Fig. 6.4)",
                          claims=(I_II_BOUNDARY, CONTOUR_17_NONDIM, STAR), regimes=REGIMES_I_III)
    f["fig7_3B"] = Figure(figure="Fig. 7.3B", caption="Antagonistic joint driven by the beetle's optimised "
                                                       "activation profiles: amplitude over η_a × η_j",
                          claims=(CONTOUR_17_NONDIM, DEFAULT_7_3B), regimes=REGIMES_I_III)
    for panel, limbs in (("C", "FeTi joint actuated"), ("D", "CFe and FeTi joints free")):
        f[f"fig7_3{panel}"] = Figure(figure=f"Fig. 7.3{panel}",
                                     caption=f"Fixed-body beetle leg, {limbs}: FeTi amplitude over η_a × η_j",
                                     claims=(CONTOUR_17, DEFAULT_7_3CD), regimes=REGIMES_I_III)
    walking = (REGION_OF_INTEREST,)
    f["fig7_6_cfe_rmse_deg"] = Figure(figure="Fig. 7.6A", caption="Walking beetle: CFe tracking error over f × S_mass",
                                      claims=(EPSILON_3, *walking))
    f["fig7_6_p2p_ratio"] = Figure(figure="Fig. 7.6B", caption="Walking beetle: amplitude ratio over f × S_mass",
                                   claims=(P2P_1, *walking))
    f["fig7_6_mean_speed_cm_s"] = Figure(figure="Fig. 7.6C", caption="Walking beetle: speed over f × S_mass",
                                         claims=(*walking, BLUE_CROSS))
    f["fig7_6_forward_distance_cm"] = Figure(figure="Fig. 7.6D",
                                             caption="Walking beetle: forward distance over f × S_mass",
                                             claims=(*walking, BLUE_CROSS))
    # The thesis's panels: (A) eta_j, (B) eta_a, (C) the feedback gain alpha (Fig. 7.8's caption).
    for panel, name, what, symbol in (("A", "eta_j_scale", "joint stiffness", "η_j"), ("B", "eta_a", "muscle stiffness", "η_a"),
                                      ("C", "alpha", "controller gain", "α")):
        f[f"fig7_8_{name}"] = Figure(figure=f"Fig. 7.8{panel}", caption=f"Uneven ground: forward distance at 0.2×, "
                                                                         f"1×, 5× {what}", summary=FIG7_8_SUMMARY,
                                     variant=symbol)
    return f


#: preset name -> its figure, caption, claims and regimes.
FIGURES: dict[str, Figure] = _build()
#: The reference map of chapter 6 (sec. 6.2.2), the one a first visit shows.
REFERENCE = "fig6_4B"


def figure_of(preset: str, title: str = "") -> Figure:
    """The entry of ``preset``, or one made from its ``title`` ("Fig. 7.3B: ..." -> figure
    "Fig. 7.3B", caption the rest) with no claims."""
    if preset in FIGURES:
        return FIGURES[preset]
    head, _, rest = title.partition(":")
    return Figure(figure=head.strip() if rest else preset, caption=rest.strip() or title)


def claims_on(preset: str, axes: list[str], metrics: str | set[str]) -> list[Claim]:
    """The claims of ``preset`` that a map over ``axes`` recording ``metrics`` (its metric, or a
    set: its metric and the others its cells record) can show: lines, regions and points whose
    names are all among its axes (a point's other names are the map's fixed values, not checked
    here), contours of one of its metrics."""
    metrics = {metrics} if isinstance(metrics, str) else set(metrics)
    out = []
    for c in figure_of(preset).claims:
        if isinstance(c, Contour):
            if c.metric in metrics:
                out.append(c)
        elif isinstance(c, Point):
            if set(axes) <= c.names():
                out.append(c)
        elif c.names() and c.names() <= set(axes):
            out.append(c)
    return out
