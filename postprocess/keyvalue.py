"""key=value parameters of every stage: one parser, one kind of error.

A stage declares its defaults (the type of each default is the parameter's type),
numeric ranges and, for words, the accepted choices; bad input is refused with a
message naming the parameter and what it accepts, before any work starts."""


class ParamError(ValueError):
    pass


def parse_key_values(pairs, defaults, ranges, choices=None, what="parameter"):
    choices = choices or {}
    p = dict(defaults)
    for item in pairs:
        k, eq, v = item.partition("=")
        if not eq:
            raise ParamError(f"'{item}': expected key=value")
        if k not in defaults:
            raise ParamError(f"unknown {what} '{k}'; known: {', '.join(defaults)}")
        if k in choices:
            if v not in choices[k]:
                raise ParamError(f"{k}={v}: accepted values are {', '.join(choices[k])}")
            p[k] = v
            continue
        try:
            p[k] = int(v) if isinstance(defaults[k], int) else float(v)
        except ValueError:
            raise ParamError(f"{k}={v}: must be a number in {list(ranges[k])}")
    for k, (lo, hi) in ranges.items():
        if not (lo <= p[k] <= hi):
            raise ParamError(f"{k}={p[k]}: accepted range is [{lo}, {hi}]")
    return p
