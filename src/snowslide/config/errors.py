"""One-line messages for scenario errors: unknown keys, bad values (DESIGN §8)."""

from __future__ import annotations

import difflib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pydantic loads only with the schema
    from pydantic import BaseModel, ValidationError

from snowslide.errors import ScenarioError  # noqa: F401  (re-exported)


def unknown(kind: str, name: str, allowed: tuple[str, ...] | list[str]) -> str:
    near = difflib.get_close_matches(name, allowed, n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return f"unknown {kind} {name!r}{hint} (allowed: {', '.join(allowed)})"


def check_known_keys(
    data: dict[str, Any],
    sections: dict[str, type[BaseModel]],
    lists: tuple[str, ...] = (),
) -> None:
    """Raise :class:`ScenarioError` for a section or key the schema lacks;
    ``lists``: names of lists or tables of tables (``[[guards]]``,
    ``[materials.NAME]``) checked elsewhere."""
    names = (*sections, *lists)
    for section, body in data.items():
        if section in lists:
            continue
        if section not in sections:
            raise ScenarioError(unknown("section", section, names))
        if not isinstance(body, dict):
            raise ScenarioError(f"[{section}] must be a table of keys, got {body!r}")
        check_table_keys(body, list(sections[section].model_fields), section,
                         f"[{section}]")  # fmt: skip


def check_table_keys(body, allowed: list[str], prefix: str, label: str) -> None:
    """Raise :class:`ScenarioError` for a key of the table ``body`` not in
    ``allowed``, named ``prefix.key`` (with the nearest allowed one), and the
    keys of ``label`` listed."""
    for key in body:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            hint = f"; did you mean '{prefix}.{near[0]}'?" if near else ""
            raise ScenarioError(
                f"unknown key {f'{prefix}.{key}'!r}{hint} (keys of {label}: "
                f"{', '.join(allowed)})"
            )


def format_validation_error(exc: ValidationError) -> str:
    """The first validation error as ``key = value: what is allowed``."""
    errors = exc.errors(include_url=False)
    err = errors[0]
    msg = err["msg"]
    loc = err["loc"]
    if len(loc) >= 2 and loc[0] == "guards" and isinstance(loc[1], int):
        # a [[guards]] table: guards[n].key (its own checks name only the key)
        prefix = f"guards[{loc[1]}]."
        if msg.startswith("Value error, "):
            return prefix + msg.removeprefix("Value error, ")
        key = prefix + ".".join(str(p) for p in loc[2:3])
        return f"{key} = {err.get('input')!r}: {msg[0].lower()}{msg[1:]}"
    if msg.startswith("Value error, "):
        return msg.removeprefix("Value error, ")
    field = [str(p) for p in err["loc"][:2]]
    key = ".".join(field)
    value = err.get("input")
    # a union ("a number or 'auto'") reports one error per member: merge them
    members = [e for e in errors if [str(p) for p in e["loc"][:2]] == field]
    if len(members) > 1:
        allowed = []
        for e in members:
            if e["type"] == "literal_error":
                allowed.append(e["ctx"]["expected"])
            else:
                allowed.append(f"a {str(e['loc'][2]).replace('float', 'number')}")
        return f"{key} = {value!r}: allowed {' or '.join(allowed)}"
    return f"{key} = {value!r}: {msg[0].lower()}{msg[1:]}"
