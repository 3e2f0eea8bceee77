"""The playbook language: text play files (``*.ply``) and playbook files (``*.plb``).

CMDragons style (../shared/reference/algorithms.md §1.1), in SI units. A play file::

    # comment (anywhere; to the end of the line)
    PLAY Corner Pass                          # the name is the rest of the line
    APPLICABLE normal_play offense in_their_corner   # a line is a conjunction ...
    APPLICABLE our_freekick in_their_corner          # ... and lines are alternatives
    DONE aborted normal_play !offense         # status: succeeded failed aborted completed
    TIMEOUT 15                                # seconds of normal play; 25 when left out
    OROLE 1 most_downfield                    # opponent role: best_shot most_downfield
                                              #   most_upfield closest_to_ball closest_to_shot
                                              #   best_pass goalie
    ROLE 1                                    # roles 1 .. 10, numbered without gaps
      pass 2                                  # one tactic per line: the role's sequence
      mark 1 shot
    ROLE 2
      receive_pass {F rect 0.5 0.1 0.9 0.6}
      shoot aim
    FILL defend_point {F -0.6 0} 0 0.7       # optional: this play's fill-in list

Grammar (one directive per line; tokens are separated by blanks, a ``{...}`` group is one token)::

    play       := PLAY name-rest-of-line  { directive }
    directive  := APPLICABLE pred+ | DONE status pred+ | TIMEOUT number | OROLE int selector
                | ROLE int tactic-line+ | FILL tactic
    pred       := ["!"] name [ "{" number* "}" ]          e.g. !ball_x_gt{1.5}
    tactic     := name { arg | flag | option }
    arg        := number | point | region | word          (role and orole refs are integers)
    option     := name "=" (number | point | region | word)
    point      := "{" [frame] number number "}"            {1 -0.5}  {B 0.3 0}  {FS 0.8 0.7}
    region     := "{" [frame] ("rect" x1 y1 x2 y2 | "circle" x y r) "}"
    frame      := letters out of B (ball-relative), F (fractions of the half length/width),
                  S (mirror y to the ball's side); B and F exclude each other

Positional arguments bind to the tactic's parameters in order (required ones first); flags and
options may stand anywhere after the name. Everything is checked against the `PredicateRegistry`
and `TacticRegistry` the caller passes (the defaults when it passes none): names (with a
did-you-mean), argument counts and kinds, role references to roles of the same play (not its own
role), OROLE references to declared opponent roles. A playbook file::

    # weight  play name
    1.0  Offense Shoot
    0.5  Offense Pass
    OROLE 8 most_downfield       # opponent roles for the fill-in list
    FILL mark 8 shot             # fill-in roles, in order (see smallsize.strategy.playbook)
    FILL block

Play files are loaded from a directory (every ``*.ply`` in it, by their PLAY names, which must be
unique there); the playbook refers to plays by name. Every error is a `PlayParseError` whose text
starts with ``<file>:<line>:``. Nothing is ever evaluated as code.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from smallsize.strategy.defaults import default_predicate_registry, default_tactic_registry
from smallsize.strategy.errors import PlayParseError, did_you_mean
from smallsize.strategy.play import (
    MAX_ROLES,
    OROLE_SELECTORS,
    Arg,
    DoneRule,
    Frame,
    Keyword,
    Number,
    ORole,
    ORoleRef,
    Play,
    PlayStatus,
    Point,
    Predicate,
    Region,
    Role,
    RoleRef,
    TacticCall,
)
from smallsize.strategy.playbook import Playbook, PlaybookEntry
from smallsize.strategy.registry import ArgKind, ParamSpec, PredicateRegistry, TacticRegistry

__all__ = [
    "DEFAULT_TIMEOUT",
    "format_playbook",
    "MAX_OROLE",
    "PLAYBOOK_KEYWORDS",
    "PLAY_KEYWORDS",
    "load_play",
    "load_playbook",
    "load_plays",
    "parse_play",
    "parse_playbook",
]

DEFAULT_TIMEOUT = 25.0  # s, CMDragons' default when a play has no TIMEOUT line
MAX_OROLE = 19  # highest opponent-role number (11 opponents, numbers free to choose)
PLAY_KEYWORDS = ("PLAY", "APPLICABLE", "DONE", "TIMEOUT", "OROLE", "ROLE", "FILL")
PLAYBOOK_KEYWORDS = ("OROLE", "FILL")
_STATUSES = tuple(s.value for s in PlayStatus)

_NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_INT_RE = re.compile(r"[+-]?\d+")
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_PRED_RE = re.compile(r"(!?)([A-Za-z_][A-Za-z0-9_]*)(?:\{([^{}]*)\})?")
_KEYWORD_RE = re.compile(r"[A-Z][A-Z_]*")
_OPTION_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)=(.*)")


# --------------------------------------------------------------------------------------------
# Lines and tokens


@dataclass(frozen=True)
class _Tok:
    text: str
    col: int  # 1-based column of the token's first character


@dataclass
class _Src:
    """One file's text, for errors that show the offending line."""

    file: str
    lines: list[str]

    def error(self, lineno: int, message: str, col: int | None = None) -> PlayParseError:
        src = self.lines[lineno - 1] if 1 <= lineno <= len(self.lines) else None
        return PlayParseError(message, self.file, lineno, col, src)


def _strip_comment(text: str) -> str:
    i = text.find("#")
    return text if i < 0 else text[:i]


def _tokenize(src: _Src, lineno: int) -> list[_Tok]:
    text = _strip_comment(src.lines[lineno - 1])
    toks: list[_Tok] = []
    i, n = 0, len(text)
    while i < n:
        if text[i].isspace():
            i += 1
            continue
        start = i
        while i < n and not text[i].isspace():
            c = text[i]
            if c == "}":
                raise src.error(lineno, "unexpected '}' without a '{' before it", i + 1)
            if c == "{":
                close = text.find("}", i + 1)
                inner_open = text.find("{", i + 1)
                if close < 0:
                    msg = f"expected '}}' to close the '{{' at column {i + 1}"
                    raise src.error(lineno, msg, i + 1)
                if 0 <= inner_open < close:
                    raise src.error(lineno, "unexpected '{' inside braces", inner_open + 1)
                i = close + 1
                if i < n and not text[i].isspace():
                    raise src.error(lineno, f"expected a blank after '}}', got '{text[i]}'", i + 1)
                break
            i += 1
        toks.append(_Tok(text[start:i], start + 1))
    return toks


def _rest_of_line(src: _Src, lineno: int, after: _Tok) -> str:
    text = _strip_comment(src.lines[lineno - 1])
    return text[after.col - 1 + len(after.text) :].strip()


def _as_number(text: str) -> float | None:
    if _NUMBER_RE.fullmatch(text) is None:
        return None
    v = float(text)
    return v if math.isfinite(v) else None


def _as_int(text: str) -> int | None:
    return int(text) if _INT_RE.fullmatch(text) else None


def _n_args(n: int) -> str:
    return "1 argument" if n == 1 else f"{n} arguments"


# --------------------------------------------------------------------------------------------
# Predicates


def _parse_predicate(src: _Src, lineno: int, tok: _Tok, registry: PredicateRegistry) -> Predicate:
    m = _PRED_RE.fullmatch(tok.text)
    if m is None:
        raise src.error(
            lineno,
            f"expected a predicate (name, !name or name{{args}}), got '{tok.text}'",
            tok.col,
        )
    neg, name, inner = m.group(1) == "!", m.group(2), m.group(3)
    name_col = tok.col + (1 if neg else 0)
    spec = registry.get(name)
    if spec is None:
        raise src.error(lineno, f"unknown predicate '{name}'{registry.suggest(name)}", name_col)
    words = inner.split() if inner is not None else []
    if inner is not None and spec.arity == 0:
        raise src.error(lineno, f"predicate {name} takes no arguments, got '{tok.text}'", tok.col)
    if inner is None and spec.arity > 0:
        example = name + "{" + " ".join("1" for _ in spec.params) + "}"
        what = ", ".join(p.describe() for p in spec.params)
        raise src.error(
            lineno,
            f"predicate {name} expects {_n_args(spec.arity)} in braces: {what}; e.g. {example}",
            tok.col,
        )
    if len(words) != spec.arity:
        what = ", ".join(p.describe() for p in spec.params)
        raise src.error(
            lineno,
            f"predicate {name} expects {_n_args(spec.arity)}: {what}; got {len(words)}",
            tok.col,
        )
    args: list[float] = []
    for w, p in zip(words, spec.params, strict=True):
        if p.kind is ArgKind.INTEGER:
            v = _as_int(w)
            if v is None:
                raise src.error(
                    lineno, f"predicate {name} expects an integer {p.name}, got '{w}'", tok.col
                )
        else:
            v = _as_number(w)
            if v is None:
                raise src.error(
                    lineno, f"predicate {name} expects a number {p.name}, got '{w}'", tok.col
                )
        _check_bounds(src, lineno, tok.col, p, v, f"predicate {name}")
        args.append(v)
    return Predicate(name, tuple(args), neg, lineno, tok.col)


def _check_bounds(src: _Src, lineno: int, col: int, p: ParamSpec, v: float, owner: str) -> None:
    if p.minimum is not None and v < p.minimum:
        raise src.error(lineno, f"{owner}: {p.name} must be >= {p.minimum:g}, got {v:g}", col)
    if p.maximum is not None and v > p.maximum:
        raise src.error(lineno, f"{owner}: {p.name} must be <= {p.maximum:g}, got {v:g}", col)


# --------------------------------------------------------------------------------------------
# Tactic arguments


def _parse_brace(src: _Src, lineno: int, tok: _Tok, p: ParamSpec, owner: str) -> Point | Region:
    want = "a point {x y}" if p.kind is ArgKind.POINT else "a region {rect x1 y1 x2 y2}"
    if not (tok.text.startswith("{") and tok.text.endswith("}")):
        raise src.error(
            lineno, f"expected {want} for {p.name} of {owner}, got '{tok.text}'", tok.col
        )
    parts = tok.text[1:-1].split()
    shape: str | None = None
    letters = ""
    nums: list[float] = []
    for w in parts:
        v = _as_number(w)
        if v is not None:
            nums.append(v)
            continue
        if nums:
            raise src.error(lineno, f"expected a number in '{tok.text}', got '{w}'", tok.col)
        if w in ("rect", "circle"):
            if shape is not None:
                raise src.error(lineno, f"two shapes in '{tok.text}'", tok.col)
            shape = w
        elif re.fullmatch(r"[BFS]+", w):
            letters += w
        else:
            hint = did_you_mean(w, ("rect", "circle", "B", "F", "S"))
            raise src.error(
                lineno,
                f"unknown word '{w}' in '{tok.text}' (frames B, F, S; shapes rect, circle){hint}",
                tok.col,
            )
    if "B" in letters and "F" in letters:
        raise src.error(
            lineno,
            f"'{tok.text}': a point is ball-relative (B) or in field fractions (F), not both",
            tok.col,
        )
    if len(set(letters)) != len(letters):
        raise src.error(lineno, f"'{tok.text}': a frame letter is repeated", tok.col)
    frame = Frame.BALL if "B" in letters else Frame.FIELD if "F" in letters else Frame.ABSOLUTE
    mirror = "S" in letters
    if p.kind is ArgKind.POINT:
        if shape is not None:
            raise src.error(
                lineno,
                f"expected a point {{x y}} for {p.name} of {owner}, got a region '{tok.text}'",
                tok.col,
            )
        if len(nums) != 2:
            raise src.error(
                lineno,
                f"expected a point {{x y}} (two numbers) for {p.name} of {owner}, got '{tok.text}'",
                tok.col,
            )
        return Point(nums[0], nums[1], frame, mirror)
    if shape is None:
        raise src.error(
            lineno,
            f"expected a region {{rect x1 y1 x2 y2}} or {{circle x y r}} for {p.name} of "
            f"{owner}, got '{tok.text}'",
            tok.col,
        )
    need = 4 if shape == "rect" else 3
    if len(nums) != need:
        raise src.error(
            lineno,
            f"a {shape} region takes {need} numbers, got {len(nums)} in '{tok.text}'",
            tok.col,
        )
    if shape == "circle" and nums[2] <= 0:
        raise src.error(lineno, f"a circle's radius must be > 0, got {nums[2]:g}", tok.col)
    return Region(shape, tuple(nums), frame, mirror)


def _parse_arg(src: _Src, lineno: int, tok: _Tok, p: ParamSpec, owner: str) -> Arg:
    text = tok.text
    if p.kind in (ArgKind.POINT, ArgKind.REGION):
        return _parse_brace(src, lineno, tok, p, owner)
    if p.kind is ArgKind.KEYWORD:
        if text in p.choices:
            return Keyword(text)
        raise src.error(
            lineno,
            f"expected {p.describe()} for {owner}, got '{text}'{did_you_mean(text, p.choices)}",
            tok.col,
        )
    if p.kind in (ArgKind.INTEGER, ArgKind.ROLE, ArgKind.OROLE):
        v = _as_int(text)
        if v is None:
            what = {
                ArgKind.INTEGER: f"an integer {p.name}",
                ArgKind.ROLE: f"a role number for {p.name}",
                ArgKind.OROLE: f"an OROLE number for {p.name}",
            }[p.kind]
            raise src.error(lineno, f"expected {what} of {owner}, got '{text}'", tok.col)
        if p.kind is ArgKind.ROLE:
            if not 1 <= v <= MAX_ROLES:
                raise src.error(
                    lineno, f"{owner}: role numbers are 1 to {MAX_ROLES}, got {v}", tok.col
                )
            return RoleRef(v)
        if p.kind is ArgKind.OROLE:
            if not 0 <= v <= MAX_OROLE:
                raise src.error(
                    lineno, f"{owner}: OROLE numbers are 0 to {MAX_OROLE}, got {v}", tok.col
                )
            return ORoleRef(v)
        _check_bounds(src, lineno, tok.col, p, v, owner)
        return Number(float(v), integer=True)
    v = _as_number(text)
    if v is None:
        raise src.error(lineno, f"expected {p.describe()} for {owner}, got '{text}'", tok.col)
    _check_bounds(src, lineno, tok.col, p, v, owner)
    return Number(v, integer=_INT_RE.fullmatch(text) is not None)


@dataclass
class _Ref:
    """A role or OROLE reference checked once the whole play is read."""

    lineno: int
    col: int
    tactic: str
    value: RoleRef | ORoleRef


def _parse_tactic(
    src: _Src, lineno: int, toks: list[_Tok], registry: TacticRegistry, refs: list[_Ref]
) -> TacticCall:
    head = toks[0]
    name = head.text
    spec = registry.get(name)
    if spec is None:
        raise src.error(lineno, f"unknown tactic '{name}'{registry.suggest(name)}", head.col)
    positional: list[_Tok] = []
    flags: set[str] = set()
    options: dict[str, Arg] = {}
    for tok in toks[1:]:
        m = _OPTION_RE.fullmatch(tok.text)
        if m is not None and not tok.text.startswith("{"):
            key, val = m.group(1), m.group(2)
            o = spec.option(key)
            if o is None:
                known = ", ".join(x.name for x in spec.options) or "none"
                hint = did_you_mean(key, [x.name for x in spec.options])
                raise src.error(
                    lineno, f"{name} has no option '{key}' (options: {known}){hint}", tok.col
                )
            if key in options:
                raise src.error(lineno, f"option '{key}' given twice", tok.col)
            if not val:
                raise src.error(lineno, f"expected a value after '{key}='", tok.col)
            val_tok = _Tok(val, tok.col + len(key) + 1)
            options[key] = _parse_arg(src, lineno, val_tok, o, name)
        elif tok.text in spec.flags:
            if tok.text in flags:
                raise src.error(lineno, f"flag '{tok.text}' given twice", tok.col)
            flags.add(tok.text)
        else:
            positional.append(tok)
    req = len(spec.required)
    most = len(spec.params)
    if len(positional) > most:
        extra = positional[most]
        hint = ""
        if _NAME_RE.fullmatch(extra.text):
            hint = did_you_mean(extra.text, spec.flags)
            if not hint and spec.flags:
                hint = f" (flags: {', '.join(sorted(spec.flags))})"
        raise src.error(
            lineno,
            f"too many arguments for {name}: expected '{spec.signature()}', "
            f"got '{extra.text}'{hint}",
            extra.col,
        )
    if len(positional) < req:
        count = _n_args(req) if req == most else f"{req} to {most} arguments"
        what = ", ".join(p.describe() for p in spec.params)
        raise src.error(
            lineno,
            f"{name} expects {count}: {what}; got {len(positional)}",
            head.col,
        )
    args: list[Arg] = []
    for tok, p in zip(positional, spec.params, strict=False):
        a = _parse_arg(src, lineno, tok, p, name)
        if isinstance(a, RoleRef | ORoleRef):
            refs.append(_Ref(lineno, tok.col, name, a))
        args.append(a)
    bound = tuple(
        (p.name, args[i] if i < len(args) else p.default) for i, p in enumerate(spec.params)
    )
    return TacticCall(
        name=name,
        args=tuple(args),
        line=lineno,
        file=src.file,
        flags=frozenset(flags),
        options=tuple(options.items()),
        bound=bound,
        active=spec.active,
    )


# --------------------------------------------------------------------------------------------
# Play files


@dataclass
class _RoleDraft:
    number: int
    lineno: int
    col: int
    tactics: list[TacticCall] = field(default_factory=list)
    refs: list[_Ref] = field(default_factory=list)


def _check_keyword(src: _Src, lineno: int, tok: _Tok, keywords: Iterable[str]) -> None:
    if _KEYWORD_RE.fullmatch(tok.text):
        raise src.error(
            lineno, f"unknown keyword '{tok.text}'{did_you_mean(tok.text, keywords)}", tok.col
        )


def _parse_oline(src: _Src, lineno: int, toks: list[_Tok], seen: dict[int, int]) -> ORole:
    if len(toks) < 2 or _as_int(toks[1].text) is None:
        got = f"'{toks[1].text}'" if len(toks) > 1 else "end of line"
        col = toks[1].col if len(toks) > 1 else None
        raise src.error(lineno, f"expected an OROLE number (0 to {MAX_OROLE}), got {got}", col)
    n = int(toks[1].text)
    if not 0 <= n <= MAX_OROLE:
        raise src.error(lineno, f"OROLE numbers are 0 to {MAX_OROLE}, got {n}", toks[1].col)
    if n in seen:
        raise src.error(lineno, f"OROLE {n} declared twice (first at line {seen[n]})", toks[1].col)
    if len(toks) < 3:
        raise src.error(
            lineno,
            f"expected a selector after OROLE {n} ({', '.join(OROLE_SELECTORS)}), got end of line",
        )
    sel = toks[2]
    if sel.text not in OROLE_SELECTORS:
        raise src.error(
            lineno,
            f"unknown OROLE selector '{sel.text}' (selectors: {', '.join(OROLE_SELECTORS)})"
            f"{did_you_mean(sel.text, OROLE_SELECTORS)}",
            sel.col,
        )
    if len(toks) > 3:
        raise src.error(lineno, f"unexpected '{toks[3].text}' after OROLE {n}", toks[3].col)
    seen[n] = lineno
    return ORole(n, sel.text, lineno)


def parse_play(
    text: str,
    file: str = "<play>",
    *,
    predicates: PredicateRegistry | None = None,
    tactics: TacticRegistry | None = None,
) -> Play:
    """Parse and validate one play. Raises `PlayParseError` with the file and line."""
    preds = predicates if predicates is not None else default_predicate_registry()
    tacs = tactics if tactics is not None else default_tactic_registry()
    src = _Src(str(file), text.splitlines())
    name: str | None = None
    play_line = 0
    applicable: list[tuple[Predicate, ...]] = []
    done: list[DoneRule] = []
    timeout: float | None = None
    timeout_line = 0
    oroles: dict[int, int] = {}
    orole_list: list[ORole] = []
    roles: dict[int, _RoleDraft] = {}
    fill: list[TacticCall] = []
    fill_refs: list[_Ref] = []
    current: _RoleDraft | None = None

    def close_role() -> None:
        if current is not None and not current.tactics:
            raise src.error(
                current.lineno,
                f"ROLE {current.number} has no tactics; expected one tactic per line after it",
                current.col,
            )

    for lineno in range(1, len(src.lines) + 1):
        toks = _tokenize(src, lineno)
        if not toks:
            continue
        head = toks[0]
        kw = head.text
        if name is None and kw != "PLAY":
            if kw not in PLAY_KEYWORDS:
                _check_keyword(src, lineno, head, PLAY_KEYWORDS)
            raise src.error(
                lineno, f"expected 'PLAY <name>' before anything else, got '{kw}'", head.col
            )
        if kw in PLAY_KEYWORDS:
            close_role()
            current = None
        if kw == "PLAY":
            if name is not None:
                raise src.error(
                    lineno,
                    f"a file holds one play; a second PLAY here (the first is at line {play_line})",
                    head.col,
                )
            name = _rest_of_line(src, lineno, head)
            if not name:
                raise src.error(lineno, "expected a play name after PLAY")
            play_line = lineno
        elif kw == "APPLICABLE":
            if len(toks) < 2:
                raise src.error(lineno, "expected at least one predicate after APPLICABLE")
            applicable.append(tuple(_parse_predicate(src, lineno, t, preds) for t in toks[1:]))
        elif kw == "DONE":
            if len(toks) < 2:
                raise src.error(
                    lineno,
                    f"expected a status ({', '.join(_STATUSES)}) after DONE, got end of line",
                )
            st = toks[1]
            if st.text not in _STATUSES:
                raise src.error(
                    lineno,
                    f"expected a status ({', '.join(_STATUSES)}) after DONE, got "
                    f"'{st.text}'{did_you_mean(st.text, _STATUSES)}",
                    st.col,
                )
            if len(toks) < 3:
                raise src.error(lineno, f"expected at least one predicate after DONE {st.text}")
            conds = tuple(_parse_predicate(src, lineno, t, preds) for t in toks[2:])
            done.append(DoneRule(PlayStatus(st.text), conds, lineno))
        elif kw == "TIMEOUT":
            if timeout is not None:
                raise src.error(
                    lineno, f"TIMEOUT given twice (first at line {timeout_line})", head.col
                )
            if len(toks) < 2:
                raise src.error(
                    lineno, "expected a number of seconds after TIMEOUT, got end of line"
                )
            v = _as_number(toks[1].text)
            if v is None:
                raise src.error(
                    lineno,
                    f"expected a number of seconds after TIMEOUT, got '{toks[1].text}'",
                    toks[1].col,
                )
            if v <= 0:
                raise src.error(lineno, f"TIMEOUT must be > 0 s, got {v:g}", toks[1].col)
            if len(toks) > 2:
                raise src.error(
                    lineno,
                    f"unexpected '{toks[2].text}' after TIMEOUT {toks[1].text}",
                    toks[2].col,
                )
            timeout, timeout_line = v, lineno
        elif kw == "OROLE":
            orole_list.append(_parse_oline(src, lineno, toks, oroles))
        elif kw == "ROLE":
            if len(toks) < 2 or _as_int(toks[1].text) is None:
                got = f"'{toks[1].text}'" if len(toks) > 1 else "end of line"
                col = toks[1].col if len(toks) > 1 else None
                raise src.error(
                    lineno, f"expected a role number (1 to {MAX_ROLES}) after ROLE, got {got}", col
                )
            n = int(toks[1].text)
            if not 1 <= n <= MAX_ROLES:
                raise src.error(lineno, f"role numbers are 1 to {MAX_ROLES}, got {n}", toks[1].col)
            if n in roles:
                raise src.error(
                    lineno,
                    f"ROLE {n} declared twice (first at line {roles[n].lineno})",
                    toks[1].col,
                )
            if len(toks) > 2:
                raise src.error(
                    lineno,
                    f"unexpected '{toks[2].text}' after ROLE {n}: tactics go on the lines after "
                    "it, one per line",
                    toks[2].col,
                )
            current = _RoleDraft(n, lineno, head.col)
            roles[n] = current
        elif kw == "FILL":
            if len(toks) < 2:
                raise src.error(lineno, "expected a tactic after FILL")
            call = _parse_tactic(src, lineno, toks[1:], tacs, fill_refs)
            fill.append(call)
        elif current is not None:
            _check_keyword(src, lineno, head, PLAY_KEYWORDS)
            current.tactics.append(_parse_tactic(src, lineno, toks, tacs, current.refs))
        else:
            _check_keyword(src, lineno, head, PLAY_KEYWORDS)
            hint = " (tactic lines go after a ROLE line)" if head.text in tacs else ""
            raise src.error(
                lineno,
                f"expected a keyword ({', '.join(PLAY_KEYWORDS)}), got '{head.text}'{hint}",
                head.col,
            )
    close_role()

    if name is None:
        raise src.error(1, "missing PLAY line: expected 'PLAY <name>' as the first line")
    if not applicable:
        raise src.error(play_line, f"play '{name}' has no APPLICABLE line; expected at least one")
    if not roles:
        raise src.error(play_line, f"play '{name}' has no ROLE; expected ROLE 1 and its tactics")
    numbers = sorted(roles)
    for i, n in enumerate(numbers, start=1):
        if n != i:
            r = roles[n]
            raise src.error(
                r.lineno,
                f"ROLE {n} without ROLE {i}: roles are numbered 1, 2, 3 ... without gaps",
                r.col,
            )
    k = len(numbers)
    for r in roles.values():
        for ref in r.refs:
            _check_ref(src, ref, k, oroles, own=r.number)
    for ref in fill_refs:
        if isinstance(ref.value, RoleRef):
            raise src.error(
                ref.lineno, f"a FILL tactic cannot refer to a role ({ref.tactic})", ref.col
            )
        _check_ref(src, ref, k, oroles, own=None)
    return Play(
        name=name,
        file=src.file,
        line=play_line,
        applicable=tuple(applicable),
        done=tuple(done),
        timeout=DEFAULT_TIMEOUT if timeout is None else timeout,
        roles=tuple(Role(n, tuple(roles[n].tactics), roles[n].lineno) for n in numbers),
        oroles=tuple(orole_list),
        fill=tuple(fill),
    )


def _check_ref(
    src: _Src, ref: _Ref, n_roles: int, oroles: Mapping[int, int], own: int | None
) -> None:
    v = ref.value
    if isinstance(v, RoleRef):
        if v.role > n_roles:
            raise src.error(
                ref.lineno,
                f"{ref.tactic} {v.role} refers to ROLE {v.role}, but the play has roles 1 to "
                f"{n_roles}",
                ref.col,
            )
        if own is not None and v.role == own:
            raise src.error(
                ref.lineno, f"{ref.tactic} {v.role} in ROLE {own} refers to its own role", ref.col
            )
    elif v.orole not in oroles:
        declared = ", ".join(str(n) for n in sorted(oroles)) or "none"
        raise src.error(
            ref.lineno,
            f"{ref.tactic} {v.orole} refers to OROLE {v.orole}, which is not declared "
            f"(declared: {declared})",
            ref.col,
        )


def load_play(
    path: str | Path,
    *,
    predicates: PredicateRegistry | None = None,
    tactics: TacticRegistry | None = None,
) -> Play:
    """Parse one ``.ply`` file."""
    p = Path(path)
    return parse_play(_read(p), str(p), predicates=predicates, tactics=tactics)


def _read(p: Path) -> str:
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise PlayParseError(f"not a UTF-8 text file ({e.reason})", str(p), 1) from None


def load_plays(
    directory: str | Path,
    *,
    predicates: PredicateRegistry | None = None,
    tactics: TacticRegistry | None = None,
) -> dict[str, Play]:
    """Every ``*.ply`` file in ``directory`` (sorted by file name), by PLAY name."""
    d = Path(directory)
    if not d.is_dir():
        raise FileNotFoundError(f"no plays directory {d}")
    preds = predicates if predicates is not None else default_predicate_registry()
    tacs = tactics if tactics is not None else default_tactic_registry()
    plays: dict[str, Play] = {}
    for path in sorted(d.glob("*.ply")):
        play = load_play(path, predicates=preds, tactics=tacs)
        if play.name in plays:
            first = plays[play.name]
            src = _Src(play.file, _read(path).splitlines())
            raise src.error(
                play.line,
                f"duplicate play name '{play.name}' (also in {first.file}:{first.line})",
            )
        plays[play.name] = play
    return plays


# --------------------------------------------------------------------------------------------
# Playbook files


def parse_playbook(
    text: str,
    file: str,
    plays: Mapping[str, Play],
    *,
    tactics: TacticRegistry | None = None,
    plays_dir: str = "the plays directory",
) -> Playbook:
    """Parse a playbook that refers by name to ``plays``; raises `PlayParseError`."""
    tacs = tactics if tactics is not None else default_tactic_registry()
    src = _Src(str(file), text.splitlines())
    entries: list[PlaybookEntry] = []
    seen: dict[str, int] = {}
    oroles: dict[int, int] = {}
    orole_list: list[ORole] = []
    fill: list[TacticCall] = []
    fill_refs: list[_Ref] = []
    for lineno in range(1, len(src.lines) + 1):
        toks = _tokenize(src, lineno)
        if not toks:
            continue
        head = toks[0]
        if head.text == "OROLE":
            orole_list.append(_parse_oline(src, lineno, toks, oroles))
            continue
        if head.text == "FILL":
            if len(toks) < 2:
                raise src.error(lineno, "expected a tactic after FILL")
            fill.append(_parse_tactic(src, lineno, toks[1:], tacs, fill_refs))
            continue
        if head.text in PLAY_KEYWORDS:
            raise src.error(
                lineno,
                f"{head.text} belongs in a play file; a playbook has '<weight> <play name>', "
                "OROLE and FILL lines",
                head.col,
            )
        if _KEYWORD_RE.fullmatch(head.text) and _as_number(head.text) is None:
            _check_keyword(src, lineno, head, PLAYBOOK_KEYWORDS)
        w = _as_number(head.text)
        if w is None or w < 0:
            raise src.error(
                lineno,
                f"expected a weight (a number >= 0) before the play name, got '{head.text}'",
                head.col,
            )
        pname = _rest_of_line(src, lineno, head)
        if not pname:
            raise src.error(lineno, f"expected a play name after the weight {head.text}")
        if pname not in plays:
            raise src.error(
                lineno,
                f"no play named '{pname}' in {plays_dir}{did_you_mean(pname, plays)}",
                toks[1].col,
            )
        if pname in seen:
            raise src.error(
                lineno,
                f"play '{pname}' is listed twice (first at line {seen[pname]})",
                toks[1].col,
            )
        seen[pname] = lineno
        entries.append(PlaybookEntry(plays[pname], w, lineno))
    if not entries:
        raise src.error(1, "the playbook lists no plays; expected '<weight> <play name>' lines")
    for ref in fill_refs:
        if isinstance(ref.value, RoleRef):
            raise src.error(
                ref.lineno, f"a FILL tactic cannot refer to a role ({ref.tactic})", ref.col
            )
        _check_ref(src, ref, 0, oroles, own=None)
    for e in entries:
        for o in e.play.oroles:
            if o.number in oroles:
                raise PlayParseError(
                    f"OROLE {o.number} is also declared by the playbook ({src.file}:"
                    f"{oroles[o.number]}); use another number",
                    e.play.file,
                    o.line,
                )
    return Playbook(tuple(entries), tuple(fill), tuple(orole_list), src.file)


def load_playbook(
    path: str | Path,
    plays_dir: str | Path | None = None,
    *,
    predicates: PredicateRegistry | None = None,
    tactics: TacticRegistry | None = None,
) -> Playbook:
    """Load a ``.plb`` file; its plays come from ``plays_dir`` (default: the file's folder)."""
    p = Path(path)
    d = Path(plays_dir) if plays_dir is not None else p.parent
    tacs = tactics if tactics is not None else default_tactic_registry()
    plays = load_plays(d, predicates=predicates, tactics=tacs)
    return parse_playbook(_read(p), str(p), plays, tactics=tacs, plays_dir=f"{d}/")


def format_playbook(playbook: Playbook, weights: Mapping[str, float] | None = None) -> str:
    """A playbook file for ``playbook``, with ``weights`` (e.g. the learned ones) in place of the
    priors; `parse_playbook` reads it back to the same plays, fill-ins and weights."""
    lines = [
        "# smallsize playbook" + (" with learned weights (prior in the comment)" if weights else "")
    ]
    for e in playbook.entries:
        w = e.weight if weights is None else weights.get(e.play.name, e.weight)
        note = f"  # w0 {e.weight:g}" if weights is not None else ""
        lines.append(f"{w:.17g} {e.play.name}{note}")
    lines += [f"OROLE {o.number} {o.selector}" for o in playbook.oroles]
    lines += [f"FILL {call}" for call in playbook.fill]
    return "\n".join(lines) + "\n"
