"""The thesis's numbers are stated once, in sim/data/thesis.py: no other source file of sim/
(nor the dashboard's static files) writes one of the key values as a literal."""

import ast
import re
from pathlib import Path


from sim.data import thesis

ROOT = Path(__file__).resolve().parents[3]
HOME = ROOT / "sim" / "data" / "thesis.py"
#: Key values, as the thesis prints them: g, the tibia and L_0 (sec. 4.6.1), the tibia's mass,
#: Tables 5.2 and 5.5's simulated values, Table 5.2's experimental peaks, the beetle's body length.
KEY = ("981", "2.28", "2.052", "0.0149", "121.81", "0.2064", "143.59", "0.2274", "125.63", "0.4898",
       "154.93", "0.3614", "121.71", "155.9", "121.62", "155.66", "1.41")


def literal(value: str) -> re.Pattern:
    """``value`` as a standalone number: not inside a longer number or a name (981 but not
    9810 or 0.981 or x981; 2.28 but not 2.285 or 12.28), with optional trailing zeros
    (981.0, 155.90)."""
    zeros = r"0*" if "." in value else r"(?:\.0*)?"
    return re.compile(r"(?<![\w.])" + re.escape(value) + zeros + r"(?!\w|\.\d)")


def hits(path: Path) -> list[str]:
    text = path.read_text(encoding="utf-8")
    out = []
    for value in KEY:
        for m in literal(value).finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            out.append(f"{path.relative_to(ROOT)}:{line}: {value}")
    return out


def test_the_pattern_finds_standalone_numbers_only():
    p = literal("981")
    assert p.search("g = 981.0") and p.search("981 cm") and p.search("[-981.0]") and p.search("(981,")
    assert not p.search("9810") and not p.search("0.981") and not p.search("x981") and not p.search("981.5")
    q = literal("2.28")
    assert q.search("l = 2.28,") and q.search("2.280 cm") and not q.search("12.28") and not q.search("2.285")
    assert not literal("1.41").search("1.414") and not literal("155.9").search("155.91")


def test_the_key_values_are_the_thesis_modules():
    """Each key value is one of thesis.py's literals (so the list above is not stale)."""
    numbers = {float(n.value) for n in ast.walk(ast.parse(HOME.read_text())) if isinstance(n, ast.Constant)
               and isinstance(n.value, float)}
    assert {float(v) for v in KEY} <= numbers
    assert thesis.G_CGS == 981.0 and thesis.TIBIA_LENGTH_CM == 2.28 and thesis.EXTENSOR_L0_CM == 2.052


def test_no_key_value_is_repeated_in_sim():
    found = [h for p in sorted((ROOT / "sim").rglob("*.py")) if p != HOME for h in hits(p)]
    assert not found, "the thesis's numbers belong in sim/data/thesis.py:\n" + "\n".join(found)


def test_no_key_value_is_repeated_in_static():
    """The "place my joint" form takes its defaults from GET /api/models (physical_inputs)."""
    files = [p for p in sorted((ROOT / "static").rglob("*")) if p.suffix in {".html", ".js", ".css"}]
    found = [h for p in files for h in hits(p)]
    assert not found, "\n".join(found)


def test_no_key_value_is_repeated_in_app():
    """The service's examples and defaults take the thesis's numbers from sim (POST /api/scale's
    example: the physical inputs' declared defaults)."""
    found = [h for p in sorted((ROOT / "app").rglob("*.py")) for h in hits(p)]
    assert not found, "the thesis's numbers belong in sim/data/thesis.py:\n" + "\n".join(found)
