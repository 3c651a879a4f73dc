"""The one check of an element's fields: what the Python builder and the model file accept.

:meth:`BondGraph.add <bondgraph.model.BondGraph.add>`,
:meth:`~bondgraph.model.BondGraph.with_element`,
:meth:`~bondgraph.model.BondGraph.from_arrays` and the model-file loader
(:mod:`bondgraph.io.schema`) all check an element here, so they accept and
refuse the same elements with the same words. The rules come from the
element table (:data:`~bondgraph.elements.KINDS`): the fields a kind takes,
its laws, whether an input drives it; names follow the grammar of
:mod:`bondgraph.checks`; an expression given as text is parsed by
:func:`bondgraph.expr.expression_names` (and never evaluated).

* A value or a modulus is a finite number, an expression as text (a
  parameter's name is one), or None. A boolean is not a number.
* A kind takes only its fields (a TF no law); a value and a law, a value and
  a modulus, a law and a conductance law are not given together; a source
  driven by an input is given no value or modulus as well (the input would
  drive it and the number be ignored).
* ``params`` map names to numbers or expressions (the element's own
  constants, named ``A.K``: so not ``e``, ``f``, ``p`` or ``q``, which name its
  variables); ``monotone`` is True or
  False, and True only with a law; ``domain`` is one of
  :data:`~bondgraph.elements.DOMAINS`.

Whether a number suits its kind (a capacitance is positive, a resistance not
negative, a modulus not zero) is checked when the equations are evaluated,
where the values of parameters are known too.

Examples
--------
>>> check_element("TF", {"name": "T", "law": "q*2"})
Traceback (most recent call last):
...
bondgraph.errors.ModelError: element 'T': a TF takes no 'law'; 'law' is for C, I, R
>>> check_element("R", {"name": "R1", "value": 2.0, "law": "f**3"})
Traceback (most recent call last):
...
bondgraph.errors.ModelError: element 'R1': give either a value or a law, not both
>>> check_element("Se", {"name": "V"})
Element(name='V', kind='Se', value=None, input='V', law=None, conductance_law=None, modulus=None, \
params={}, monotone=False, domain=None)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from .checks import describe, is_plain_name, name_problem, shown
from .elements import KINDS, Element, ElementKind, FrozenMap, kind_of
from .errors import ModelError, ModelFileError, wrong_type
from .expr import expression_names
from .functions import FUNCTIONS
from .variables import DOMAINS, QUANTITIES, qualified

__all__ = [
    "CHANGEABLE",
    "KIND_FIELDS",
    "Problem",
    "check_element",
    "element_problems",
    "kind_fields",
    "made_element",
    "output_problem",
    "parameter_name_problem",
    "plain",
    "refused",
    "value_problem",
]

#: The fields a kind may or may not take (see :attr:`~bondgraph.elements.ElementKind.fields`).
KIND_FIELDS = ("value", "input", "law", "conductance_law", "modulus")
#: The fields :meth:`~bondgraph.model.BondGraph.with_element` may change.
CHANGEABLE = (*KIND_FIELDS, "params", "monotone", "domain")


class Problem(NamedTuple):
    """One problem of an element: the field it is in (``"value"``, ``"params"`` ...), and the message.

    ``key`` is the local parameter a ``params`` problem is about; ``wrong_type``
    marks a value of the wrong type (a list where a number is expected).
    """

    field: str
    text: str
    wrong_type: bool = False
    key: object = None


def plain(value: object) -> object:
    """A numpy number as the Python number it is (``np.int64(2)`` -> ``2``); anything else as it is.

    Examples
    --------
    >>> plain(np.int64(2)), plain(np.bool_(True)), plain("k")
    (2, True, 'k')
    """
    if isinstance(value, (np.integer, np.floating, np.bool_)):
        return value.item()
    return value


@functools.lru_cache(maxsize=4096)
def _parse_problem(text: str) -> str | None:
    """Why ``text`` is not an expression (the parser's words), or None: once per text."""
    try:
        expression_names(text)
    except ModelFileError as error:
        return error.message
    return None


def value_problem(value: object, where: str) -> Problem | None:
    """Why ``value`` cannot be a value (of an element, a parameter, a local parameter); None if it can.

    A finite number, an expression as text, or None. The problem's field is
    left empty for the caller to fill in.

    Examples
    --------
    >>> value_problem(2.0, "element 'R1' value") is None, value_problem("1/k", "parameter 'C'") is None
    (True, True)
    >>> value_problem(True, "element 'R1' value").text
    "element 'R1' value: expected a number or a name, found a boolean True"
    >>> value_problem(10**400, "element 'R1' value").text
    "element 'R1' value: expected a finite number, found an integer of 401 digits"
    """
    value = plain(value)
    if value is None:
        return None
    if isinstance(value, bool):
        return Problem("", f"{where}: expected a number or a name, found a boolean {value!r}", True)
    if isinstance(value, (int, float)):
        try:
            finite = math.isfinite(value)
        except OverflowError:  # an integer beyond the floats
            return Problem("", f"{where}: expected a finite number, found {describe(value)}")
        return None if finite else Problem("", f"{where}: expected a finite number, found {value!r}")
    if not isinstance(value, str):
        return Problem("", f"{where}: expected a number or a name, found {describe(value)}", True)
    if not value.strip():
        return Problem("", f"{where}: expected a number or a name, found an empty string")
    problem = _parse_problem(value)
    return None if problem is None else Problem("", f"{where}: {problem}")


def parameter_name_problem(name: object, what: str) -> str | None:
    """Why ``name`` cannot name a parameter, an input or a state (names read alone in expressions).

    The grammar of :func:`bondgraph.checks.name_problem`, and no Python
    keyword or function of expressions.

    Examples
    --------
    >>> parameter_name_problem("exp", "parameter")
    "parameter 'exp' clashes with the function exp() of expressions; rename it"
    """
    problem = name_problem(name, what, in_expressions=True)
    if problem is None and name in FUNCTIONS:
        return f"{what} {name!r} clashes with the function {name}() of expressions; rename it"
    return problem


def output_problem(text: str) -> str | None:
    """Why ``text`` cannot be an output of a model (a plain name or an expression), or None.

    Examples
    --------
    >>> output_problem("C1.e") is None, output_problem("u - C1.e") is None
    (True, True)
    >>> output_problem("C1.e +")
    "output 'C1.e +': missing operand at column 7 of 'C1.e +'; expected a number, a name, a function call or '('"
    """
    if is_plain_name(text.strip()):
        return None
    problem = _parse_problem(text)
    return None if problem is None else f"output {shown(text)}: {problem}"


def _text_problem(value: object, where: str, label: str) -> Problem | None:
    """An input or a law must be a non-empty string."""
    if value is None or (isinstance(value, str) and value.strip()):
        return None
    return Problem(label, f"{where}: {label} must be a non-empty string, found {shown(value)}",
                   not isinstance(value, str))


def element_problems(
    kind: object, fields: Mapping[str, object], *, name_given: bool = True, where: str | None = None
) -> list[Problem]:
    """Every problem of an element of ``kind`` with ``fields`` (``name``, ``value``, ``law`` ...).

    ``fields`` holds ``name`` and any of ``value``, ``input``, ``law``,
    ``conductance_law``, ``modulus``, ``params``, ``monotone`` and
    ``domain`` (missing ones are None, or False for ``monotone``). With
    ``name_given=False`` the name is an existing element's (hierarchical for
    one of a component) and is not checked again. ``where`` names the element
    in messages (default ``element 'R1'``).

    Examples
    --------
    >>> [p.text for p in element_problems("Se", {"name": "V", "value": 2.0, "input": "u"})]
    ["element 'V': give either value (2.0) or input ('u'), not both: a Se is driven by one of them"]
    """
    name = fields.get("name")
    where = where or f"element {shown(name)}"
    problems: list[Problem] = []
    if name_given:
        text = name_problem(name, "element")
        if text:
            problems.append(Problem("name", text, not isinstance(name, str)))
    spec = kind_of(kind)
    if spec is None:
        problems.append(Problem("kind", f"{where}: unknown kind {shown(kind)}; expected one of {', '.join(KINDS)}",
                                isinstance(kind, bool) or not isinstance(kind, (str, int))))
    given = {key: plain(fields.get(key)) for key in KIND_FIELDS}
    for key in ("value", "modulus"):
        problem = value_problem(given[key], f"{where} {key}")
        if problem:
            problems.append(problem._replace(field=key))
    problems += _params_problems(fields.get("params"), where)
    for key in ("input", "law", "conductance_law"):
        wrong = _text_problem(given[key], where, key)
        if wrong:
            problems.append(wrong)
            continue
        item = given[key]
        if not isinstance(item, str):
            continue
        found = parameter_name_problem(item, f"{where} input") if key == "input" else _parse_problem(item)
        if found:
            problems.append(Problem(key, found if key == "input" else f"{where} {key}: {found}"))
    if spec is not None:
        problems += _kind_problems(where, spec, given)
    if spec is not None and spec.is_driven and isinstance(name, str) and all(
        given[key] is None for key in ("value", "input", "modulus")
    ):  # driven by an input named after it, which must be a name an expression can read
        text = parameter_name_problem(name, f"{where}, driven by an input of its name (given neither value nor "
                                      "input): input")
        if text and name_problem(name, "element") is None:
            problems.append(Problem("name", text))
    problems += _flag_problems(where, fields, given)
    return problems


def _params_problems(params: object, where: str) -> list[Problem]:
    if params is None:
        return []
    if not isinstance(params, Mapping):
        return [Problem(
            "params",
            f"{where}: params: expected a mapping of names to numbers or expressions, found {describe(params)}",
            True,
        )]
    problems = []
    for key, item in params.items():
        text = parameter_name_problem(key, f"{where} parameter")
        if text is None and key in QUANTITIES:  # the element's own constant A.K: not a variable A.e
            suffixes = sorted(QUANTITIES)
            text = (f"{where} parameter name {key!r}: expected a name other than {', '.join(suffixes)}, which "
                    f"name the element's variables ({', '.join(qualified('X', x) for x in suffixes)})")
        if text:
            problems.append(Problem("params", text, not isinstance(key, str), key))
        problem = value_problem(item, f"{where} parameter {shown(key)}")
        if problem:
            problems.append(problem._replace(field="params", key=key))
    return problems


def _kind_problems(where: str, spec: ElementKind, given: Mapping[str, object]) -> list[Problem]:
    """The fields ``spec`` takes, and the ones that exclude each other."""
    problems = []
    for key in KIND_FIELDS:
        if given[key] is not None and key not in spec.fields:
            allowed = sorted(k.name for k in KINDS.values() if key in k.fields)
            problems.append(Problem(
                key, f"{where}: a {spec.name} takes no {key!r}; {key!r} is for {', '.join(allowed)}"
            ))
    value, law, conductance_law, modulus = (given[k] for k in ("value", "law", "conductance_law", "modulus"))
    if spec.law_arguments and value is not None and (law or conductance_law):
        problems.append(Problem("value", f"{where}: give either a value or a law, not both"))
    if value is not None and modulus is not None:
        problems.append(Problem(
            "modulus",
            f"{where}: give either value ({value!r}) or modulus ({modulus!r}), not both: "
            f"a {spec.name} has one parameter",
        ))
    if law is not None and conductance_law is not None:
        problems.append(Problem("conductance_law", f"{where}: give either law or conductance_law, not both"))
    if spec.is_driven and given["input"] is not None:
        for key in ("value", "modulus"):
            if given[key] is not None:  # the input would drive it and the number be ignored
                problems.append(Problem(
                    key,
                    f"{where}: give either {key} ({shown(given[key])}) or input ({shown(given['input'])}), "
                    f"not both: a {spec.name} is driven by one of them",
                ))
    return problems


def _flag_problems(where: str, fields: Mapping[str, object], given: Mapping[str, object]) -> list[Problem]:
    problems = []
    monotone = plain(fields.get("monotone", False))
    if not isinstance(monotone, bool):
        problems.append(Problem("monotone", f"{where}: monotone must be true or false, found {shown(monotone)}", True))
    elif monotone and given["law"] is None and given["conductance_law"] is None:
        problems.append(Problem(
            "monotone", f"{where}: monotone: true declares a law strictly monotone, but it has no law"
        ))
    domain = fields.get("domain")
    if domain is not None and not isinstance(domain, str):
        problems.append(Problem("domain", f"{where}: domain: expected text, found {shown(domain)}", True))
    elif domain is not None and domain not in DOMAINS:
        problems.append(Problem(
            "domain", f"{where}: unknown domain {shown(domain)}; expected one of {', '.join(DOMAINS)}"
        ))
    return problems


def kind_fields(spec: ElementKind, fields: Mapping[str, object]) -> dict[str, object]:
    """The fields of ``KIND_FIELDS`` an element of kind ``spec`` has, with those its kind gives by default.

    A source given neither a value nor an input (nor a modulus) is driven by
    an input named after it; a value of a kind that keeps its parameter in
    ``modulus`` (MTF, MGY) is its modulus; an element given neither a value
    nor a law gets its kind's default laws.

    Examples
    --------
    >>> kind_fields(KINDS["Se"], {"name": "V"})["input"], kind_fields(KINDS["MTF"], {"name": "M", "value": "x"})
    ('V', {'value': None, 'input': None, 'law': None, 'conductance_law': None, 'modulus': 'x'})
    """
    given = {key: plain(fields.get(key)) for key in KIND_FIELDS}
    if spec.is_driven and given["value"] is None and given["input"] is None and given["modulus"] is None:
        given["input"] = fields["name"]
    if spec.parameter_field == "modulus" and given["modulus"] is None:
        given["modulus"], given["value"] = given["value"], None
    if given["value"] is None and given["law"] is None and given["conductance_law"] is None:
        given["law"] = spec.default_laws.get("law")
        given["conductance_law"] = spec.default_laws.get("conductance_law")
    return given


def made_element(spec: ElementKind, fields: Mapping[str, object]) -> Element:
    """The element of kind ``spec`` with checked ``fields``, and the fields its kind gives (:func:`kind_fields`)."""
    params = fields.get("params") or {}
    return Element(
        name=fields["name"],  # type: ignore[arg-type]
        kind=spec.name,
        params=FrozenMap({key: plain(item) for key, item in params.items()}),  # type: ignore[attr-defined]
        monotone=bool(plain(fields.get("monotone", False))),
        domain=fields.get("domain"),  # type: ignore[arg-type]
        **kind_fields(spec, fields),  # type: ignore[arg-type]
    )


def check_element(kind: object, fields: Mapping[str, object], *, name_given: bool = True) -> Element:
    """The element of ``kind`` with ``fields``, if it has no problem (see :func:`element_problems`).

    Raises
    ------
    ModelError
        Listing every problem (a :class:`~bondgraph.errors.ModelTypeError`,
        also a TypeError, when one of them is a value of the wrong type).
    """
    problems = element_problems(kind, fields, name_given=name_given)
    if problems:
        raise refused(problems)
    spec = kind_of(kind)
    assert spec is not None
    return made_element(spec, fields)


def refused(problems: list[Problem], *extra: str) -> ModelError:
    """One ModelError for ``problems`` (and ``extra`` messages); a ModelTypeError when a type is wrong."""
    kind = wrong_type(ModelError) if any(p.wrong_type for p in problems) else ModelError
    return kind.collected([p.text for p in problems] + list(extra))  # type: ignore[return-value]
