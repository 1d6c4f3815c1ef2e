"""A documented safe arithmetic subset for numbers written in data files.

Scenario and robot files are data: no code runs from them.  Where a number may
be written as an expression (``"pi/2"``, ``"-90*deg"``, ``"asin(0.2/0.48)"``),
only this grammar is accepted:

* numeric literals, the names ``pi``, ``e``, ``tau``, ``deg`` (= pi/180);
* unary ``+ -`` and binary ``+ - * / **``, parentheses;
* the functions ``sqrt sin cos tan asin acos atan atan2 exp log abs``;
* for parametric curves, caller-supplied variable names (``t``).

Anything else (attribute access, indexing, calls of other names, strings,
comprehensions, lambdas) is refused with :class:`armctl.errors.InputError`, and so are
a function called with the wrong number of arguments (``atan2(1)``), an expression longer
than :data:`MAX_LENGTH` characters or nested deeper than :data:`MAX_DEPTH`.  Error
messages quote at most :data:`SHOWN` characters of the expression, control characters
escaped, so every error is one short line.
"""

import ast
import math
import operator
import warnings
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

from .errors import InputError

CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e, "tau": math.tau, "deg": math.pi / 180}
FUNCTIONS: tuple[str, ...] = (
    "sqrt",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "exp",
    "log",
    "abs",
)
#: How many arguments each function takes.
ARITY: dict[str, int] = {name: 2 if name == "atan2" else 1 for name in FUNCTIONS}
#: The longest expression accepted, characters.
MAX_LENGTH = 1000
#: The deepest nesting accepted (operators, calls and their operands), levels.
MAX_DEPTH = 100
#: How many characters of an expression an error message quotes.
SHOWN = 60
_BUILTIN: dict[str, Callable[..., Any]] = {"abs": abs}
_FLOAT_MAX = int(
    1.7976931348623157e308
)  # the largest finite float, as an integer  # math has fabs, not abs
_BINOPS: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNOPS: dict[type, Callable[[Any], Any]] = {ast.UAdd: operator.pos, ast.USub: operator.neg}


def shown_value(value: Any) -> str:
    """``repr(value)`` for an error message, shortened like :func:`shown`; a value Python
    cannot print (an integer of more than 4300 digits inside) is named, not printed."""
    try:
        return shown(repr(value))
    except ValueError:
        return f"a {type(value).__name__} holding an integer too large to print"


def counted(n: int, noun: str) -> str:
    """``"1 number"``, ``"3 numbers"``: a count with its noun in the right number."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def shown(text: str) -> str:
    """``text`` for an error message: at most :data:`SHOWN` characters, control chars escaped."""
    cut = text if len(text) <= SHOWN else text[: SHOWN - 3] + "..."
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in cut)


def compile_expression(text: str, variables: tuple[str, ...] = ()) -> Callable[..., Any]:
    """Parse ``text`` once; return ``f(namespace, **variables)`` evaluating it.

    ``namespace`` is the module of the function implementations (``math`` or
    ``jax.numpy``), so the same expression can be evaluated on floats or traced.
    """
    if not isinstance(text, str):
        raise InputError(f"expected an expression string, got {type(text).__name__}")
    show = shown(text)
    if len(text) > MAX_LENGTH:
        raise InputError(
            f"expression '{show}': {len(text)} characters, longer than the limit {MAX_LENGTH}"
        )
    try:
        with warnings.catch_warnings():  # "invalid decimal literal" would print a 2nd line
            warnings.simplefilter("ignore", SyntaxWarning)
            tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise InputError(f"cannot read expression '{show}': {err.msg}") from None
    except (ValueError, RecursionError, MemoryError) as err:  # null bytes, deep nesting
        reason = str(err) or "nested too deeply"
        raise InputError(f"cannot read expression '{show}': {reason}") from None
    text = show  # what the messages below quote

    def check(node: ast.AST, depth: int = 0) -> None:
        if depth > MAX_DEPTH:
            raise InputError(f"expression '{text}': nested deeper than {MAX_DEPTH} levels")
        if isinstance(node, ast.Expression):
            check(node.body, depth)
        elif isinstance(node, ast.Constant):
            if not isinstance(node.value, int | float) or isinstance(node.value, bool):
                raise InputError(f"expression '{text}': only numbers are allowed")
        elif isinstance(node, ast.Name):
            if node.id not in CONSTANTS and node.id not in variables:
                allowed = sorted([*CONSTANTS, *variables])
                raise InputError(
                    f"expression '{text}': unknown name '{node.id}' (allowed: {', '.join(allowed)})"
                )
        elif isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            check(node.left, depth + 1)
            check(node.right, depth + 1)
        elif isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
            check(node.operand, depth + 1)
        elif isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                raise InputError(
                    f"expression '{text}': only the functions {', '.join(FUNCTIONS)} may be called"
                )
            if node.keywords:
                raise InputError(f"expression '{text}': keyword arguments are not allowed")
            want = ARITY[node.func.id]
            if len(node.args) != want or any(isinstance(a, ast.Starred) for a in node.args):
                raise InputError(
                    f"expression '{text}': {node.func.id} takes {want} "
                    f"argument{'s' if want > 1 else ''}, got {len(node.args)}"
                )
            for arg in node.args:
                check(arg, depth + 1)
        else:
            raise InputError(f"expression '{text}': '{type(node).__name__}' is not allowed")

    check(tree)

    def evaluate(node: ast.AST, ns: ModuleType, env: Mapping[str, Any]) -> Any:
        if isinstance(node, ast.Expression):
            return evaluate(node.body, ns, env)
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            return env[node.id] if node.id in env else CONSTANTS[node.id]
        if isinstance(node, ast.BinOp):
            out = _BINOPS[type(node.op)](
                evaluate(node.left, ns, env), evaluate(node.right, ns, env)
            )
            if isinstance(out, complex):  # a negative number to a fractional power
                raise ValueError("the result is not a real number")
            return out
        if isinstance(node, ast.UnaryOp):
            return _UNOPS[type(node.op)](evaluate(node.operand, ns, env))
        assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        name = {"asin": "arcsin", "acos": "arccos", "atan": "arctan", "atan2": "arctan2"}.get(
            node.func.id, node.func.id
        )
        fn = getattr(ns, name, None) or getattr(ns, node.func.id, None) or _BUILTIN[name]
        return fn(*[evaluate(a, ns, env) for a in node.args])

    def run(ns: ModuleType = math, **env: Any) -> Any:
        missing = [v for v in variables if v not in env]
        if missing:
            raise InputError(f"expression '{text}': no value for {', '.join(missing)}")
        try:
            return evaluate(tree, ns, env)
        except OverflowError:
            raise InputError(f"expression '{text}': the result is too large") from None
        except (ZeroDivisionError, ValueError) as err:
            raise InputError(f"expression '{text}': {err}") from None

    return run


def number(value: Any, where: str) -> float:
    """A float from a TOML number or a constant expression string."""
    if isinstance(value, bool):
        raise InputError(f"{where}: expected a number, got {shown_value(value)}")
    if isinstance(value, int) and abs(value) > _FLOAT_MAX:
        raise InputError(f"{where}: an integer of {value.bit_length()} bits is too large")
    if isinstance(value, int | float):
        result = float(value)
    elif isinstance(value, str):
        try:
            result = float(compile_expression(value)(math))
        except InputError as err:
            raise InputError(f"{where}: {err}") from None
    else:
        raise InputError(
            f"{where}: expected a number, got {type(value).__name__} {shown_value(value)}"
        )
    if not math.isfinite(result):
        raise InputError(f"{where}: {shown_value(value)} is not finite")
    return result


def numbers(value: Any, where: str, length: int | None = None) -> list[float]:
    """A list of floats (numbers or expression strings) of an optional exact length."""
    if not isinstance(value, list | tuple):
        raise InputError(f"{where}: expected a list of numbers, got {shown_value(value)}")
    if length is not None and len(value) != length:
        raise InputError(f"{where}: expected {counted(length, 'number')}, got {len(value)}")
    return [number(v, f"{where}[{i}]") for i, v in enumerate(value)]
