"""Strategy: the playbook language, plays, play selection and adaptive weights (STP's "P").

- `playbook_lang`: parse and validate ``.ply`` play files and ``.plb`` playbooks.
- `play`: the typed parsed form (Play, Role, TacticCall, Point, Predicate ...).
- `registry` / `defaults`: the predicate and tactic vocabularies plays are checked against.
- `playbook`: a playbook, and how plays with fewer roles than robots are filled in.
- `selection`: the per-frame play selector (roulette wheel, DONE/TIMEOUT, credit).
- `game_states`: game-state predicate names, and which state changes end the running play.
- `weights`: the adaptive weights and their persistence.
"""

from pathlib import Path

from smallsize.strategy.defaults import (
    GAME_STATE_PREDICATES,
    default_predicate_registry,
    default_tactic_registry,
)
from smallsize.strategy.errors import PlayParseError
from smallsize.strategy.game_states import RESTART_STATES, breaks_play, game_state_name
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
from smallsize.strategy.playbook_lang import (
    format_playbook,
    load_play,
    load_playbook,
    load_plays,
    parse_play,
    parse_playbook,
)
from smallsize.strategy.registry import (
    ArgKind,
    Evaluator,
    ParamSpec,
    PredicateRegistry,
    PredicateSpec,
    TacticRegistry,
    TacticSpec,
)
from smallsize.strategy.selection import (
    CREDIT_OUTCOME,
    CreditEvent,
    PlayDecision,
    PlayRun,
    PlaySelector,
    SelectionParams,
    TacticStatus,
)
from smallsize.strategy.weights import PlayWeights

# The shipped playbook: plays/ at the repository root (an editable install or a checkout).
DEFAULT_PLAYS_DIR = Path(__file__).resolve().parents[3] / "plays"
DEFAULT_PLAYBOOK = DEFAULT_PLAYS_DIR / "default.plb"

__all__ = [
    "CREDIT_OUTCOME",
    "DEFAULT_PLAYBOOK",
    "DEFAULT_PLAYS_DIR",
    "GAME_STATE_PREDICATES",
    "MAX_ROLES",
    "OROLE_SELECTORS",
    "Arg",
    "ArgKind",
    "CreditEvent",
    "DoneRule",
    "Evaluator",
    "Frame",
    "Keyword",
    "Number",
    "ORole",
    "ORoleRef",
    "ParamSpec",
    "Play",
    "PlayDecision",
    "PlayParseError",
    "PlayRun",
    "PlaySelector",
    "PlayStatus",
    "PlayWeights",
    "Playbook",
    "PlaybookEntry",
    "Point",
    "Predicate",
    "PredicateRegistry",
    "PredicateSpec",
    "RESTART_STATES",
    "Region",
    "Role",
    "RoleRef",
    "SelectionParams",
    "TacticCall",
    "TacticRegistry",
    "TacticSpec",
    "TacticStatus",
    "breaks_play",
    "default_predicate_registry",
    "default_tactic_registry",
    "format_playbook",
    "game_state_name",
    "load_play",
    "load_playbook",
    "load_plays",
    "parse_play",
    "parse_playbook",
]
