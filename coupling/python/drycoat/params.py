"""Parameters of drycoat's stages: each declared once (name, default, unit, accepted
range or choices, one-line meaning), parsed by one parser, refused with one kind of error.

A stage script declares `PARAMS = ParamSet("stage", [Param(...), ...])`; `./Allrun`
builds a scene's parameters as the union of its stages' sets (a name may belong to one
stage only: `Scene` refuses a collision when it is declared) and prints them with
`SCENE --help`. Values are typed (int, float, word, list of floats); two runs compare
their parameters as typed values, so `cycles=1` and `cycles=1.0` are the same run.
"""
import math
import re

# a number as the stage scripts and LIGGGHTS read it: ASCII digits only (Python's float() and
# int() also take "5_000", Arabic-Indic and full-width digits, which nothing downstream does)
NUMBER_RE = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(nan|inf|infinity)", re.IGNORECASE)


def shown(text, limit=60):
    """A value as an error message shows it: at most `limit` characters."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


class ParamError(ValueError):
    """A bad parameter value; the message names the parameter and what it accepts."""


FLOATS = "floats"      # a comma-separated list of numbers, e.g. freqs=1.5,2,2.5


def format_value(v):
    """Typed value -> the text a stage script parses back to the same value."""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return ",".join(format_value(x) for x in v)
    return str(v)


class Param:
    """One parameter: `kind` is int, float, str (a word from `choices`) or FLOATS; it
    defaults to the type of `default`. `range` = (lo, hi), inclusive, for numbers (and
    each element of a list); `min_len` for lists."""

    def __init__(self, name, default, unit, help, range=None, choices=None, kind=None, min_len=1):
        self.name, self.default, self.unit, self.help = name, default, unit, help
        self.range, self.choices, self.min_len = range, tuple(choices) if choices else None, min_len
        self.kind = kind or (str if choices else type(default))
        if self.kind not in (int, float, str, FLOATS):
            raise TypeError(f"parameter {name}: unsupported kind {self.kind}")
        if self.kind in (int, float) and range is None:
            raise TypeError(f"parameter {name}: a number needs its accepted range")
        self.check(self.default)      # a declaration error shows at import, not in a run

    def accepted(self):
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind is str:
            return "a word"
        lo, hi = self.range
        if self.kind is int:
            return f"integer in [{lo}, {hi}]"
        if self.kind is FLOATS:
            return f"list of >= {self.min_len} numbers in [{lo:g}, {hi:g}]"
        return f"number in [{lo:g}, {hi:g}]"

    def parse(self, text):
        """Text -> typed value, checked. Raises ParamError naming the parameter."""
        if not isinstance(text, str):
            v = text
        elif self.kind is str:
            v = text
        elif self.kind is FLOATS:
            parts = text.split(",")
            if not all(NUMBER_RE.fullmatch(x.strip()) for x in parts):
                raise ParamError(f"{self.name}={shown(text)}: expected a comma-separated {self.accepted()}")
            v = [float(x) for x in parts]
        else:
            try:
                if not NUMBER_RE.fullmatch(text.strip()):
                    raise ValueError(text)
                v = self.kind(text)
            except ValueError:
                if self.kind is int:
                    try:
                        f = float(text)
                    except ValueError:
                        f = None
                    if f is not None and NUMBER_RE.fullmatch(text.strip()) and math.isfinite(f) and f.is_integer():
                        v = int(f)
                    else:
                        raise ParamError(f"{self.name}={shown(text)}: expected an {self.accepted()}")
                else:
                    raise ParamError(f"{self.name}={shown(text)}: expected a {self.accepted()}")
        self.check(v, text if isinstance(text, str) else None)
        return v

    def check(self, v, text=None):
        """v (typed) accepted, or ParamError; text: what the user wrote, for the message (a
        3600-digit number reads as inf)."""
        if self.choices:
            if v not in self.choices:
                raise ParamError(f"{self.name}={shown(v if text is None else text)}: accepted values are "
                                 f"{', '.join(self.choices)}")
            return
        if self.kind is str:
            return
        vals = v if self.kind is FLOATS else [v]
        if self.kind is FLOATS and len(vals) < self.min_len:
            raise ParamError(f"{self.name}={format_value(v)}: expected a {self.accepted()}")
        lo, hi = self.range
        for x in vals:
            if not (isinstance(x, (int, float)) and math.isfinite(x) and lo <= x <= hi):
                rng = f"[{lo}, {hi}]" if self.kind is int else f"[{lo:g}, {hi:g}]"
                given = format_value(v) if text is None else text
                raise ParamError(f"{self.name}={shown(given)}: accepted range is {rng}"
                                 + (" (each value)" if self.kind is FLOATS else "")
                                 + (f" {self.unit}" if self.unit not in ("", "-") else ""))

    def describe(self):
        return f"{self.name}={format_value(self.default)}", self.unit, self.accepted(), self.help


class ParamSet:
    """The parameters of one stage, in declaration order."""

    def __init__(self, stage, params):
        self.stage = stage
        self.params = {}
        for p in params:
            if p.name in self.params:
                raise TypeError(f"stage {stage}: parameter {p.name} declared twice")
            self.params[p.name] = p

    def __iter__(self):
        return iter(self.params.values())

    def __contains__(self, name):
        return name in self.params

    def names(self):
        return list(self.params)

    def defaults(self):
        return {k: p.default for k, p in self.params.items()}

    def without(self, *names):
        """The same set minus some parameters (a scene that varies them itself)."""
        return ParamSet(self.stage, [p for k, p in self.params.items() if k not in names])

    def parse(self, pairs):
        """['key=value', ...] -> full typed dict (defaults filled in). Refuses unknown and
        repeated keys."""
        values = split_pairs(pairs)
        out = self.defaults()
        for k, text in values.items():
            if k not in self.params:
                raise ParamError(f"unknown {self.stage} parameter '{k}'; known: {', '.join(self.params)}")
            out[k] = self.params[k].parse(text)
        return out

    def args(self, p):
        """Typed dict -> ['key=value', ...] for this stage's script (only its own keys)."""
        return [f"{k}={format_value(p[k])}" for k in self.params if k in p]


def split_pairs(pairs):
    """['k=v', ...] -> {k: v}; a missing '=' or a key given twice is an error."""
    out = {}
    for item in pairs:
        k, eq, v = item.partition("=")
        if not eq or not k:
            raise ParamError(f"'{item}': expected key=value")
        if k in out:
            raise ParamError(f"parameter {k} given twice ({k}={out[k]} and {k}={v}): give it once")
        out[k] = v
    return out
