"""The dashboard (static/) learns its models and metrics from GET /api/models: no model name
and no metric name of the registry may be written into it, as a quoted string, an object key
or a property name, so per-model facts cannot drift back into the page. Nor may it name the
registry's parameters (the model's and the stimuli's), write a parameter's default into a form
input, hold a flag's code, or name a stimulus kind (which metric takes which stimulus is the
registry's `stimuli` of each metric). No browser needed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sim import models
from sim import flags

STATIC = Path(__file__).resolve().parents[2] / "static"
TEXT_SUFFIXES = {".js", ".mjs", ".html", ".css", ".json", ".svg", ".txt"}


def registry_names() -> set[str]:
    names = set(models.MODELS)
    for spec in models.MODELS.values():
        names.update(m.name for m in spec.metrics)
    return names


def static_files() -> list[Path]:
    return sorted(p for p in STATIC.rglob("*") if p.is_file() and p.suffix in TEXT_SUFFIXES)


def offences(text: str, name: str) -> list[str]:
    n = re.escape(name)
    patterns = {
        "quoted": rf"([\"'`]){n}\1",
        "object key": rf"(?<![\w.$-]){n}\s*:(?!:)",
        "property": rf"(?<!\.\.)\.{n}\b",  # not a spread: [...m.params]
    }
    out = []
    for what, pattern in patterns.items():
        for m in re.finditer(pattern, text):
            line = text.count("\n", 0, m.start()) + 1
            out.append(f"line {line} ({what}): {m.group(0)!r}")
    return out


def test_the_registry_and_the_page_are_there():
    assert len(registry_names()) > len(models.MODELS) > 1
    assert any(p.suffix == ".js" for p in static_files())


@pytest.mark.parametrize("path", static_files(), ids=lambda p: str(p.relative_to(STATIC)))
def test_no_model_or_metric_name_is_hard_coded(path: Path):
    text = path.read_text(encoding="utf-8")
    found = [f"{name}: {o}" for name in sorted(registry_names()) for o in offences(text, name)]
    assert found == [], f"{path.relative_to(STATIC)} names registry entries; read them from GET /api/models"


@pytest.mark.parametrize("snippet, name", [
    ('new Set(["a_model", "b"])', "a_model"),
    ("x === 'a_model'", "a_model"),
    ("`a_model`", "a_model"),
    ("const M = { a_model: [1] };", "a_model"),
    ("catalog.models.a_model", "a_model"),
])
def test_the_check_catches_a_name(snippet, name):
    assert offences(snippet, name)


@pytest.mark.parametrize("snippet", ["a_model_dimensional", "'a_model_x'", "// a walking a_model", "#a_model-panels"])
def test_the_check_passes_other_words(snippet):
    assert offences(snippet, "a_model") == []


# ---------- parameter names ----------

# Registry parameter names that are also ordinary words of the page's code, with why; each
# maps to the patterns it is exempt from (the others still apply).
EVERY = frozenset({"quoted", "object key", "property"})
PARAM_EXCLUSIONS = {
    "name": (EVERY, "the `name` field of every declaration, preset, reading and plotly trace "
                    "(also the protocol stimulus's parameter)"),
    "count": (EVERY, "a sweep axis's cell count and the preset form's count (POST /api/sweeps), "
                     "also a pulse/spike train parameter"),
    "width": (EVERY, "plotly line and marker widths, canvas and CSS widths"),
    "mode": (EVERY, "plotly's trace mode (lines, markers)"),
    "target": (EVERY, "the DOM's event.target; a beetle run's target angle series"),
    "joint": (EVERY, "the page's 'my joint' marker and the joint type a body's trajectories show"),
    "l": (frozenset({"object key"}), "plotly's margin {l, r, t, b}"),
}


def registry_params() -> set[str]:
    names: set[str] = set()
    for spec in models.MODELS.values():
        names.update(spec.params)
        for kind in spec.stimuli:
            names.update(spec.stimulus_infos(kind))
    return names


def stimulus_kinds() -> set[str]:
    return {kind for spec in models.MODELS.values() for kind in spec.stimuli}


def without_comments(text: str) -> str:
    """`text` without /* */, <!-- --> and // comments (prose may name a parameter), lines kept."""
    blank = lambda m: "\n" * m.group(0).count("\n")  # noqa: E731
    text = re.sub(r"/\*.*?\*/", blank, text, flags=re.S)
    text = re.sub(r"<!--.*?-->", blank, text, flags=re.S)
    return re.sub(r"(?<![:\"'\w/\\])//[^\n]*", "", text)


def param_offences(text: str, name: str) -> list[str]:
    exempt = PARAM_EXCLUSIONS.get(name, (frozenset(), ""))[0]
    return [o for o in offences(without_comments(text), name) if o.split("(")[1].split(")")[0] not in exempt]


def test_the_parameters_and_their_exclusions_are_the_registrys():
    params = registry_params()
    assert {"eta_a", "kappa_j", "f_hat", "tau"} <= params
    assert set(PARAM_EXCLUSIONS) <= params, "an exclusion no longer names a parameter: drop it"


@pytest.mark.parametrize("path", static_files(), ids=lambda p: str(p.relative_to(STATIC)))
def test_no_parameter_name_is_hard_coded(path: Path):
    text = path.read_text(encoding="utf-8")
    found = [f"{name}: {o}" for name in sorted(registry_params()) for o in param_offences(text, name)]
    assert found == [], f"{path.relative_to(STATIC)} names registry parameters; read them from GET /api/models"


# ---------- parameter defaults in form inputs ----------

INPUT = re.compile(r"<input\b[^>]*>", re.S)
NUMERIC_VALUE = re.compile(r"""\bvalue\s*=\s*["']?\s*[-+]?(\d|\.\d)""")
RANGE = re.compile(r"""\btype\s*=\s*["']?range\b""")


def default_offences(html: str) -> list[str]:
    """Inputs with a numeric value written in (a slider's position, type=range, is the page's own
    state: the replay's time)."""
    out = []
    for m in INPUT.finditer(without_comments(html)):
        if NUMERIC_VALUE.search(m.group(0)) and not RANGE.search(m.group(0)):
            out.append(f"line {html.count(chr(10), 0, m.start()) + 1}: {m.group(0)!r}")
    return out


@pytest.mark.parametrize("path", [p for p in static_files() if p.suffix == ".html"],
                         ids=lambda p: str(p.relative_to(STATIC)))
def test_no_parameter_default_in_a_form(path: Path):
    found = default_offences(path.read_text(encoding="utf-8"))
    assert found == [], f"{path.relative_to(STATIC)} writes defaults into inputs; build them from GET /api/models"


# ---------- flag codes ----------

def flag_names() -> set[str]:
    return {f.name for f in flags.FLAGS}


def flag_offences(text: str) -> list[str]:
    names = sorted(flag_names())
    upper = "|".join(re.escape(n.upper()) for n in names)
    lower = "|".join(re.escape(n) for n in names)
    flaggy = r"\w*(?:flag|code)\w*(?:\[[^\]]*\])*"
    number = r"[-+]?\d+(?![\w.])"
    patterns = {
        "flag constant": rf"\b(?:const|let|var)\s+(?:{upper}|\w*FLAG\w*|\w*CODE\w*)\s*=\s*{number}",
        "compared": rf"(?i:\b{flaggy})\s*[!=]==?\s*{number}|(?<![\w.]){number}\s*[!=]==?\s*(?i:(?:[\w$]+\.)*{flaggy})",
        "assigned": rf"(?i:\b{flaggy})\s*=(?!=)\s*{number}",
        "keyed": rf"(?<![\w.$-])[\"']?(?:{lower})[\"']?\s*:\s*{number}",
    }
    code = without_comments(text)
    return [f"line {code.count(chr(10), 0, m.start()) + 1} ({what}): {m.group(0)!r}"
            for what, pattern in patterns.items() for m in re.finditer(pattern, code)]


@pytest.mark.parametrize("path", [p for p in static_files() if p.suffix in {".js", ".mjs", ".html"}],
                         ids=lambda p: str(p.relative_to(STATIC)))
def test_no_flag_code_is_hard_coded(path: Path):
    found = flag_offences(path.read_text(encoding="utf-8"))
    assert found == [], f"{path.relative_to(STATIC)} holds flag codes; look them up in GET /api/models flag_codes"


# ---------- metric-stimulus rules ----------

def stimulus_offences(text: str) -> list[str]:
    out = []
    for kind in sorted(stimulus_kinds()):
        for m in re.finditer(rf"([\"'`]){re.escape(kind)}\1", without_comments(text)):
            out.append(f"{kind}: line {text.count(chr(10), 0, m.start()) + 1}: {m.group(0)!r}")
    return out


@pytest.mark.parametrize("path", static_files(), ids=lambda p: str(p.relative_to(STATIC)))
def test_no_stimulus_kind_is_hard_coded(path: Path):
    found = stimulus_offences(path.read_text(encoding="utf-8"))
    assert found == [], (f"{path.relative_to(STATIC)} names stimulus kinds; which metric or sweep takes which "
                         "stimulus is GET /api/models (a metric's stimuli, a model's sweep_stimuli)")


# ---------- the checks themselves ----------

@pytest.mark.parametrize("snippet, name", [
    ('<input id="scale-kappa_j" name="kappa_j" type="number">', "kappa_j"),
    ("const unit = x === 'tau' ? 'τ' : x;", "tau"),
    ("physical.eta_a = 1;", "eta_a"),
    ("const body = { f_hat: 0.5 };", "f_hat"),
    ("const m = { l: 1 }; m.l", "l"),
    ("`${'m'}`", "m"),
])
def test_the_check_catches_a_parameter(snippet, name):
    assert param_offences(snippet, name)


@pytest.mark.parametrize("snippet, name", [
    ("// the rod's length `l`", "l"),
    ("/* e.g. a tau */ x", "g"),
    ("margin: { l: 60, r: 10 }", "l"),
    ("p.name === name", "name"),
    ("ev.target.value", "target"),
    ("const tau_label = 1;", "tau"),
    ("[...m.params]", "m"),
])
def test_the_parameter_check_passes_other_words(snippet, name):
    assert param_offences(snippet, name) == []


@pytest.mark.parametrize("snippet", [
    '<input id="scale-l" name="l" type="number" step="any" value="2.28" required>',
    "<input value='84' type=number>",
    '<input\n  type="number" value=".5">',
])
def test_the_check_catches_a_default(snippet):
    assert default_offences(snippet)


@pytest.mark.parametrize("snippet", [
    '<input id="play-time" type="range" min="0" max="1" step="0.01" value="0" disabled>',
    '<option value="0.25">0.25×</option>',
    '<input id="level-input" type="number" step="any" required>',
    '<input type="checkbox" id="axis-1-on" checked>',
])
def test_the_default_check_passes_other_inputs(snippet):
    assert default_offences(snippet) == []


@pytest.mark.parametrize("snippet", [
    "const UNDEFINED = 3; // sim.joints.engine.UNDEFINED",
    "const OK = 0;",
    "if (code === 0) return;",
    "if (flags[i][j] !== 4) n++;",
    "3 === cell.flag",
    "const codes = { ok: 0, undefined: 3 };",
    "entry.flag = 2;",
])
def test_the_check_catches_a_flag_code(snippet):
    assert flag_offences(snippet)


@pytest.mark.parametrize("snippet", [
    "if (code === codes.ok) return;",
    "flags.length === 0",
    "flagged.length ? 1 : 0",
    "const OK_TEXT = 'fine';",
    "margin: { l: 0 }",
    "// flag 3 is undefined",
])
def test_the_flag_check_passes_other_code(snippet):
    assert flag_offences(snippet) == []


@pytest.mark.parametrize("snippet", [
    'if (m.kind === "sine") return;',
    "needs === 'pulse'",
    '<option value="spikes">',
    "const k = `protocol`;",
    'stimulus: { kind: "none" }',
])
def test_the_check_catches_a_stimulus_kind(snippet):
    assert stimulus_offences(snippet)


@pytest.mark.parametrize("snippet", ["display: none;", "// a sine stimulus", "'sine_wave'", "kinds.includes(kind)"])
def test_the_stimulus_check_passes_other_words(snippet):
    assert stimulus_offences(snippet) == []
