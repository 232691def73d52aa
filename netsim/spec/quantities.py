"""Axis ranges sized from the data: expressions over documented stimulus quantities.

A parameter space that fits one stimulus misses the next: an FOE space sized for a
185-px image pins its winner to the edge on a 741-px one.  So an axis ``range`` may name
quantities of the stimulus instead of numbers, e.g. ``range: [-diagonal, diagonal]`` or
``range: [-width, 2 * width]``; they are resolved when the network is built for a stimulus
(:func:`netsim.experiment.simulator_for`), and ``config.resolved.yaml`` holds the numbers.
Keeping the bins and scaling the range keeps the *relative* resolution: where that is too
coarse, a finer space re-centred on the coarse winner (the paper's rescaling, Figure 7b)
does the rest in the network.

The same expressions may stand in a parameter slot a unit function, link kind or
relation declares as a ``"quantity"`` (:class:`netsim.spec.schema.Scalar`), e.g. a vote's
``velocity_noise: velocity_noise``: the measurement noise is declared once, for the data,
and every link that carries it takes the number when the network is built
(:func:`netsim.spec.network.resolve_network`; docs/your-data.md).

An expression is arithmetic (``+ - * / **``, parentheses, ``min``, ``max``, ``abs``,
``sqrt``) over numbers and the names of :data:`QUANTITIES`.  Nothing else is evaluated:
the text is parsed with :mod:`ast` and only those nodes are allowed.
"""

from __future__ import annotations

import ast
import functools
import math
from collections.abc import Mapping

#: The stimulus quantities an axis range may name, with their units.
QUANTITIES: dict[str, str] = {
    "width": "columns of the retina (px)",
    "height": "rows of the retina (px)",
    "diagonal": "hypot(width, height) (px): the longest line in the image",
    "focal_length": "the stimulus's focal length (px); image sequences that have one",
    "n_frames": "frames of the stimulus",
    "n_records": "3-d flow records (tracks) of a Tracks stimulus",
    "speed_max": "largest record speed |v| over all frames (length units per frame)",
    "distance_max": "largest record distance |x| from the viewer's origin (length units)",
    "velocity_noise": "the declared measurement noise of the records' velocities: the "
                      "per-component Gaussian standard deviation as a fraction of the "
                      "records' RMS speed (config measurement.velocity_noise, else the npz "
                      "archive's velocity_noise, else 0: exact data)",
}

_FUNCTIONS = {"min": min, "max": max, "abs": abs, "sqrt": math.sqrt}
_BINOPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
           ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
           ast.Pow: lambda a, b: a ** b}
_MAX_LENGTH = 200


def names_in(text: str) -> list[str]:
    """The quantity names an expression uses, in order; ``ValueError`` when it is not an
    expression of the allowed form (the message says what is wrong).

    Examples
    --------
    >>> names_in("-0.5 * max(width, height)")
    ['width', 'height']
    >>> names_in("width + depth")
    Traceback (most recent call last):
    ...
    ValueError: unknown quantity 'depth'; expected numbers and width, height, diagonal, ...
    >>> names_in("__import__('os')")
    Traceback (most recent call last):
    ...
    ValueError: '__import__' is not a function an axis range may call; expected min, ...
    """
    tree = _parse(text)
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id not in _FUNCTIONS and node.id not in out:
            out.append(node.id)
    return out


def evaluate(text: str, values: Mapping[str, float]) -> float:
    """The value of an expression for the quantities ``values``; ``ValueError`` when it
    names a quantity ``values`` lacks or does not give a finite number.

    Examples
    --------
    >>> evaluate("-0.5 * max(width, height)", {"width": 741, "height": 500})
    -370.5
    >>> evaluate("2 * focal_length", {"width": 64})
    Traceback (most recent call last):
    ...
    ValueError: this stimulus has no focal_length (the stimulus's focal length (px); ...)
    """
    tree = _parse(text)

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id not in values or values[node.id] is None:
                raise ValueError(f"this stimulus has no {node.id} ({QUANTITIES[node.id]})")
            return float(values[node.id])
        if isinstance(node, ast.UnaryOp):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.Call):
            return float(_FUNCTIONS[node.func.id](*(ev(a) for a in node.args)))
        raise AssertionError(node)  # pragma: no cover - _parse allows nothing else

    try:
        value = ev(tree)
    except (ZeroDivisionError, OverflowError, ValueError) as exc:
        if isinstance(exc, ValueError) and "stimulus has no" in str(exc):
            raise
        raise ValueError(f"'{text}' gives no number ({exc})") from None
    if not math.isfinite(value):
        raise ValueError(f"'{text}' gives {value}, not a finite number")
    return value


def _parse(text: str) -> ast.Expression:
    if not isinstance(text, str) or not text.strip():
        raise ValueError("expected a number or an expression over stimulus quantities")
    return _parse_text(text)


@functools.lru_cache(maxsize=1024)
def _parse_text(text: str) -> ast.Expression:
    # Cached: a network's few expressions are read at every load (a sweep's points, the
    # tests' mutants); the tree is only walked, never changed.
    if len(text) > _MAX_LENGTH:
        raise ValueError(f"an axis range expression is at most {_MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"'{text}' is not an arithmetic expression") from None
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCTIONS \
                    or node.keywords or not node.args:
                name = node.func.id if isinstance(node.func, ast.Name) else "that"
                raise ValueError(f"'{name}' is not a function an axis range may call; "
                                 f"expected {', '.join(_FUNCTIONS)}")
        elif isinstance(node, ast.Name):
            if node.id not in QUANTITIES and node.id not in _FUNCTIONS:
                raise ValueError(f"unknown quantity '{node.id}'; expected numbers and "
                                 f"{', '.join(QUANTITIES)}")
        elif isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise ValueError(f"'{text}': only numbers and quantity names")
        elif isinstance(node, ast.BinOp):
            if type(node.op) not in _BINOPS:
                raise ValueError(f"'{text}': only + - * / ** and min, max, abs, sqrt")
        elif isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                raise ValueError(f"'{text}': only + - * / ** and min, max, abs, sqrt")
        elif not isinstance(node, (ast.Expression, ast.Load, ast.operator, ast.unaryop)):
            raise ValueError(f"'{text}': only + - * / ** and min, max, abs, sqrt")
    return tree
