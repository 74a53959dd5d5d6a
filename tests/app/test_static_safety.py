"""No text reaches the dashboard's DOM as HTML: static/ never assigns ``innerHTML`` or
``outerHTML`` anything but a constant string (a quoted literal, or a template literal without
``${}``), and never calls the other HTML sinks (insertAdjacentHTML, document.write,
createContextualFragment, DOMParser, srcdoc, inline event handlers). Labels with sub- and
superscripts go through the one documented helper, ``setMarkup`` in static/js/registry.js,
which builds elements and text nodes. No browser needed (the browser side is
tests/app/test_dashboard_security.py)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

STATIC = Path(__file__).resolve().parents[2] / "static"
# A constant right-hand side: one string literal, then the end of the statement.
CONSTANT = re.compile(r"""\s*(?:"(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*'|`[^`$]*`)\s*(?:;|$|\n|\))""")
ASSIGNMENT = re.compile(r"\.(?:innerHTML|outerHTML)\s*\+?=(?!=)")
SINKS = re.compile(r"insertAdjacentHTML|document\.write(?:ln)?\s*\(|createContextualFragment|DOMParser|"
                   r"\.srcdoc\b|setAttribute\(\s*[\"'](?:on\w+|srcdoc)[\"']")
INLINE_HANDLER = re.compile(r"<[^>]*\son\w+\s*=", re.I)


def sources() -> list[Path]:
    return sorted(p for p in STATIC.rglob("*") if p.suffix in {".js", ".mjs", ".html"})


def offences(text: str) -> list[str]:
    out = []
    line = lambda i: text.count("\n", 0, i) + 1  # noqa: E731
    for m in ASSIGNMENT.finditer(text):
        if not CONSTANT.match(text, m.end()):
            out.append(f"line {line(m.start())}: {text[m.start():text.find(chr(10), m.start())].strip()}")
    for m in SINKS.finditer(text):
        out.append(f"line {line(m.start())}: {m.group(0)}")
    return out


def test_the_scan_finds_what_it_should():
    bad = ['t.innerHTML = label;', 't.innerHTML = `A: ${x}`;', 't.innerHTML += "<b>" + x;',
           'e.outerHTML = s', 'el.insertAdjacentHTML("beforeend", s)', 'document.write(x)',
           'new DOMParser().parseFromString(s, "text/html")', 'f.srcdoc = page', 'e.setAttribute("onclick", s)']
    good = ['t.innerHTML = "";', "t.innerHTML = '<b>fixed</b>';", "t.innerHTML = `<i>fixed</i>`;",
            'if (a.innerHTML === b) {}', 'setMarkup(t, subscripted(s));']
    assert all(offences(s) for s in bad), [s for s in bad if not offences(s)]
    assert not any(offences(s) for s in good), [s for s in good if offences(s)]


@pytest.mark.parametrize("path", sources(), ids=lambda p: str(p.relative_to(STATIC)))
def test_no_text_is_assigned_as_html(path: Path):
    found = offences(path.read_text(encoding="utf-8"))
    assert found == [], f"{path.relative_to(STATIC)}: use textContent, el() or setMarkup (static/js/registry.js)"


def test_the_page_has_no_inline_script_or_handler():
    html = (STATIC / "index.html").read_text(encoding="utf-8")
    assert INLINE_HANDLER.findall(html) == []
    scripts = re.findall(r"<script\b([^>]*)>(.*?)</script>", html, re.S)
    assert scripts and all("src=" in attrs and not body.strip() for attrs, body in scripts)
