"""Parse a Surface Evolver 2D string-model datafile into its elements (no geometry yet).

The subset read is what 2D foams use, written by hand, by :func:`foammesh.write_evolver`
or by Evolver's own ``dump``: ``//`` and ``/* */`` comments, ``\\`` line
continuations, case-insensitive keywords, ``PARAMETER name = value`` and
``#define name value`` used in arithmetic expressions (``+ - * / ^``, ``pi``,
``e``, ``sqrt``, ``sin``, ...; written without spaces), and the sections
``vertices``, ``edges``, ``faces`` (``facets``) and ``bodies``, up to ``read``.
What a FoamMesh cannot represent (constraints, boundaries, other models,
prescribed pressures) is refused with a :class:`FoamFormatError` naming the
file, the line and the element.
"""

from __future__ import annotations

import ast
import math
import operator
import re
from dataclasses import dataclass, field
from pathlib import Path

from .errors import FoamFormatError

_SECTIONS = {"vertices": "vertices", "edges": "edges", "faces": "faces", "facets": "faces", "bodies": "bodies"}
_UNSUPPORTED_HEADER = {
    "soapfilm": "a soapfilm (surface) model",
    "quadratic": "the quadratic model (edge midpoints)",
    "lagrange": "the Lagrange model",
    "torus": "a torus domain",
    "torus_filled": "a torus domain",
    "symmetry_group": "a symmetry group",
    "#include": "#include",
}
# Attributes that do not change the foam: skipped with their value (None: a flag without one).
_IGNORED = {
    "vertices": {"original": 1, "bare": 0, "color": 1},
    "edges": {"original": 1, "bare": 0, "color": 1, "no_refine": 0, "noncontent": 0},
    "faces": {"original": 1, "color": 1, "frontcolor": 1, "backcolor": 1, "tension": 1, "density": 1, "opacity": 1},
    "bodies": {"original": 1, "density": 1, "centerofmass": 0, "lagrange_multiplier": 1},
}
_UNSUPPORTED = {
    "constraint": "a constraint",
    "constraints": "a constraint",
    "boundary": "a parametric boundary",
    "pressure": "a prescribed pressure (no target volume)",
    "volconst": "a volume constant",
    "axial_point": "an axial point",
}
# Words that end an element's values.
_WORDS = {k: {"fixed", "tension", "density", "volume"} | v.keys() | _UNSUPPORTED.keys() for k, v in _IGNORED.items()}
_FUNCS = {
    n: getattr(math, n)
    for n in ("sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "exp", "log", "sinh", "cosh", "tanh")
}
_FUNCS |= {"abs": abs, "atan2": math.atan2, "pow": math.pow, "log10": math.log10}
_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}  # fmt: skip


@dataclass
class Element:
    """One element line: its number, its values (vertex coordinates, edge ends, face edges, body faces)."""

    id: int
    line: int
    values: list[float] = field(default_factory=list)
    fixed: bool = False
    tension: float = 1.0
    volume: float | None = None


@dataclass
class Datafile:
    """The elements of a datafile by section, each a dict id -> :class:`Element`."""

    path: Path
    vertices: dict[int, Element] = field(default_factory=dict)
    edges: dict[int, Element] = field(default_factory=dict)
    faces: dict[int, Element] = field(default_factory=dict)
    bodies: dict[int, Element] = field(default_factory=dict)

    def fail(self, line: int, msg: str) -> FoamFormatError:
        """A :class:`FoamFormatError` naming the file and the line."""
        return FoamFormatError(f"{self.path}:{line}: {msg}")


def _logical_lines(text: str) -> list[tuple[int, str]]:
    """Lines without comments, continuations joined, each with its first physical line number."""
    # Block comments may span lines: blank them but keep the newlines, so line numbers stay.
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group().count("\n"), text, flags=re.S)
    out: list[tuple[int, str]] = []
    pending, start = "", 0
    for i, raw in enumerate(text.splitlines(), start=1):
        s = raw.split("//", 1)[0].rstrip()
        if not pending:
            start = i
        if s.endswith("\\"):
            pending += s[:-1] + " "
            continue
        s = (pending + s).strip()
        pending = ""
        if s:
            out.append((start, s))
    if pending.strip():
        out.append((start, pending.strip()))
    return out


class _Parser:
    def __init__(self, path: Path) -> None:
        self.data = Datafile(path)
        self.params: dict[str, float] = {"pi": math.pi, "e": math.e}

    def number(self, tok: str, line: int, what: str) -> float:
        try:
            return float(tok)
        except ValueError:
            pass
        try:
            val = self._eval(ast.parse(tok.replace("^", "**"), mode="eval").body)
        except (SyntaxError, ValueError, TypeError, KeyError, ZeroDivisionError, OverflowError) as e:
            raise self.data.fail(line, f"{what}: cannot read {tok!r} as a number ({type(e).__name__})") from None
        if not math.isfinite(val):
            raise self.data.fail(line, f"{what}: {tok!r} is not finite")
        return val

    def _eval(self, node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.Name):
            return self.params[node.id.lower()]
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            v = self._eval(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            return float(_BINOPS[type(node.op)](self._eval(node.left), self._eval(node.right)))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id.lower() in _FUNCS:
            return float(_FUNCS[node.func.id.lower()](*(self._eval(a) for a in node.args)))
        raise ValueError("not an arithmetic expression")

    def header(self, line: int, toks: list[str], seen: dict[str, bool]) -> None:
        key = toks[0].lower()
        if key in _UNSUPPORTED_HEADER:
            raise self.data.fail(
                line, f"{_UNSUPPORTED_HEADER[key]} is not a 2D foam; read_evolver reads the string model"
            )
        if key == "string":
            seen["string"] = True
        elif key == "space_dimension":
            if len(toks) < 2 or self.number(toks[1], line, "SPACE_DIMENSION") != 2:
                raise self.data.fail(line, f"SPACE_DIMENSION {' '.join(toks[1:])}: read_evolver reads 2D foams only")
        elif key == "parameter":
            m = re.fullmatch(r"(?i)parameter\s+(\w+)\s*=\s*(\S+).*", " ".join(toks))
            if m is None:
                raise self.data.fail(line, "PARAMETER: expected 'PARAMETER name = value'")
            self.params[m.group(1).lower()] = self.number(m.group(2), line, f"parameter {m.group(1)}")
        elif key == "#define" and len(toks) >= 3:
            self.params[toks[1].lower()] = self.number(toks[2], line, f"#define {toks[1]}")
        # Every other header line (display settings, energies, counts) does not change the foam.

    def element(self, section: str, line: int, toks: list[str]) -> None:
        kind = {"vertices": "vertex", "edges": "edge", "faces": "face", "bodies": "body"}[section]
        try:
            eid = int(toks[0])
        except ValueError:
            raise self.data.fail(line, f"expected a {kind} number, got {toks[0]!r}") from None
        table: dict[int, Element] = getattr(self.data, section)
        if eid in table:
            raise self.data.fail(line, f"{kind} {eid} is defined twice (first on line {table[eid].line})")
        el = Element(eid, line)
        name = f"{kind} {eid}"
        i = 1
        # The values: coordinates (numbers or expressions), or element numbers (signed integers).
        words = _WORDS[section]
        while i < len(toks) and toks[i].lower() not in words:
            if section == "vertices":
                el.values.append(self.number(toks[i], line, name))
            elif toks[i].lstrip("+-").isdigit():
                el.values.append(int(toks[i]))
            else:
                break
            i += 1
        while i < len(toks):
            key = toks[i].lower()
            nxt = toks[i + 1] if i + 1 < len(toks) else None
            if key in _UNSUPPORTED:
                raise self.data.fail(line, f"{name} has {_UNSUPPORTED[key]}, which a foam cannot represent")
            if key == "fixed" and section in ("vertices", "edges"):
                el.fixed = True
                i += 1
            elif (section, key) in (("edges", "tension"), ("edges", "density"), ("bodies", "volume")):
                if nxt is None:
                    raise self.data.fail(line, f"{name}: {key} without a value")
                val = self.number(nxt, line, f"{name} {key}")
                if key == "volume":
                    el.volume = val
                else:
                    el.tension = val
                i += 2
            elif key in _IGNORED[section]:
                i += 1 + _IGNORED[section][key]
            else:
                raise self.data.fail(line, f"{name}: unknown attribute {toks[i]!r}")
        table[eid] = el

    def parse(self, text: str) -> Datafile:
        seen = {"string": False}
        section = None
        for line, s in _logical_lines(text):
            toks = s.split()
            key = toks[0].lower()
            if key == "read":
                break
            if key in _SECTIONS and len(toks) == 1:
                section = _SECTIONS[key]
                if not seen["string"]:
                    raise self.data.fail(line, "no STRING keyword before the elements: not a string-model datafile")
            elif section is None:
                self.header(line, toks, seen)
            else:
                self.element(section, line, toks)
        for section in ("vertices", "edges", "faces", "bodies"):
            if not getattr(self.data, section):
                raise FoamFormatError(f"{self.data.path}: no {section} section (or it is empty)")
        return self.data


def parse_datafile(path: Path) -> Datafile:
    """Read ``path`` into its elements; raises :class:`FoamFormatError` naming file, line and element."""
    try:
        text = path.read_text()
    except UnicodeDecodeError as e:
        raise FoamFormatError(f"{path}: not a text file ({e})") from None
    return _Parser(path).parse(text)
