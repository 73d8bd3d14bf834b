"""Reading a FASTSim 3 vehicle YAML (:mod:`tractive.io.importers.fastsim`): the file or text
(PyYAML, with YAML 1.2's exponents), its tables, and a quantity whose unit FASTSim names in the
key (``pwr_out_max_watts``, ``wheel_radius_inches``) as text with that unit for the Vehicle.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from tractive.errors import ParameterError
from tractive.io.files import exists, read_text

# FASTSim 3 names a quantity's unit in its key (``pwr_out_max_watts``); it also reads other units
# (``_kilowatts``, ``_pounds``, ...): the suffixes it accepts for the quantities read here.
FASTSIM_UNITS = {
    "watts": "W",
    "kilowatts": "kW",
    "horsepower": "hp",
    "kilograms": "kg",
    "pounds": "lb",
    "meters": "m",
    "kilometers": "km",
    "miles": "mi",
    "feet": "ft",
    "square_meters": "m^2",
    "square_feet": "ft^2",
    "kilogram_square_meters": "kg*m^2",
    "joules": "J",
    "kilowatt_hours": "kWh",
    "seconds": "s",
    "meters_per_second": "m/s",
    "meters_per_second_squared": "m/s^2",
    "ratio": "",
    "percent": "%",
}


TEXT = "FASTSim YAML text"
"""The origin named in errors about YAML given as text."""


class SeenTable(dict[Any, Any]):
    """A table of the YAML that records which of its keys the importer read (``get``, ``[]``,
    :func:`fs_get`), so that a key it never read is listed, not dropped (:func:`unread_keys`)."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.seen: set[Any] = set()

    def get(self, key: Any, default: Any = None) -> Any:
        self.seen.add(key)
        return super().get(key, default)

    def __getitem__(self, key: Any) -> Any:
        self.seen.add(key)
        return super().__getitem__(key)


def _seen_tables(value: Any) -> Any:
    """The parsed YAML with each table a :class:`SeenTable` (lists of tables too)."""
    if isinstance(value, dict):
        return SeenTable({k: _seen_tables(v) for k, v in value.items()})
    if isinstance(value, list):
        return [_seen_tables(v) for v in value]
    return value


FASTSIM_RUN_STATE = frozenset(
    {"save_interval", "state", "history", "sim_params", "soc_bal_iters", "soc_bal_iter_history"}
)
"""Keys of a FASTSim 3 vehicle (and of each component) that hold a simulation's state, its
recorded history or the settings of FASTSim's own solver (a hybrid's SOC-balancing iterations;
tractive balances a hybrid's charge itself), not the vehicle: never read, not listed."""


def mark_read(table: Any, *keys: Any) -> None:
    """Record ``keys`` of ``table`` (a :class:`SeenTable`) as read: the importer has used them,
    listed them as not imported, or knows them to have no effect (its docstring says which)."""
    if isinstance(table, SeenTable):
        table.seen.update(keys)


def unread_keys(table: Any, prefix: str = "") -> list[str]:
    """The dotted paths of the keys of ``table`` (a :class:`SeenTable`) that no one read, with
    a value (null, ``None`` or empty is no value), outside :data:`FASTSIM_RUN_STATE`. A table
    that was not read is named whole; one of which keys were read is searched in turn; one that
    was read but none of its keys (a part the importer lists as not imported as a whole, such
    as ``cabin``) is not."""
    if not isinstance(table, SeenTable):
        return []
    out = []
    for key, value in table.items():
        if key in FASTSIM_RUN_STATE or is_none(value) or value == {} or value == []:
            continue
        path = f"{prefix}{key}"
        if key not in table.seen:
            out.append(path)
        elif isinstance(value, SeenTable) and value.seen:
            out += unread_keys(value, path + ".")
    return out


def is_none(value: Any) -> bool:
    return value is None or (isinstance(value, str) and value.strip() in ("None", "~", ""))


FASTSIM_OTHER_SUFFIXES = ("coeff",)
"""Key endings that name another quantity, not a unit: FASTSim's dimensionless
``speed_soc_fc_on_buffer_coeff`` beside ``speed_soc_fc_on_buffer_meters_per_second``."""


def _pint_spelling(suffix: str) -> str:
    """FASTSim's (uom's) spelling of a unit in a key as pint reads it: ``inches`` -> "inches",
    ``miles_per_hour`` -> "miles/(hour)", ``kilogram_square_meters`` -> "kilogram*meters**2",
    ``meters_per_second_squared`` -> "meters/(second**2)"."""
    num: list[str] = []
    den: list[str] = []
    target, power = num, ""
    for word in suffix.split("_"):
        if word == "per":
            target = den
        elif word in ("square", "cubic"):
            power = "**2" if word == "square" else "**3"
        elif word in ("squared", "cubed") and target:
            target[-1] += "**2" if word == "squared" else "**3"
        else:
            target.append(word + power)
            power = ""
    text = "*".join(num) or "1"
    return f"{text}/({'*'.join(den)})" if den else text


def _fs_unit(suffix: str) -> str | None:
    """The unit (pint text) a key's ending names: :data:`FASTSIM_UNITS`, else any unit pint
    knows in FASTSim's spelling (``_inches``, ``_miles_per_hour``, ``_kelvin``); None when the
    ending is not a unit."""
    import pint

    from tractive.units import registry

    if suffix in FASTSIM_UNITS:
        return FASTSIM_UNITS[suffix]
    if not suffix or not all(w.isalpha() for w in suffix.split("_")):
        return None
    text = _pint_spelling(suffix)
    try:
        unit = registry().parse_units(text)
    except (pint.PintError, AttributeError, TypeError, ValueError, SyntaxError):
        return None
    return f"{unit:~C}" if unit.dimensionality else None


def _other_quantity(suffix: str) -> bool:
    """True when ``base_<suffix>`` is another quantity, ``base_<word>_<unit>`` (FASTSim's
    ``pwr_out_max_init_watts`` beside ``pwr_out_max_watts``) or a dimensionless one
    (:data:`FASTSIM_OTHER_SUFFIXES`)."""
    if suffix in FASTSIM_OTHER_SUFFIXES:
        return True
    words = suffix.split("_")
    return any(_fs_unit("_".join(words[i:])) is not None for i in range(1, len(words)))


def fs_get(table: Any, base: str, where: str, dimensionless: bool = False) -> str | None:
    """The value of quantity ``base`` in a FASTSim table as "number unit" (None if absent): the
    key ``base_<unit>`` with a unit of :data:`FASTSIM_UNITS` or any other unit pint knows in
    FASTSim's spelling (``_inches``, ``_miles_per_hour``), or ``base`` alone when
    dimensionless. Two unit variants of one quantity are an error (as in FASTSim), and so is a
    key whose ending is neither a unit nor another quantity (``cg_height_inchez``): a value is
    never dropped without a word."""
    if not isinstance(table, dict):
        return None
    found = []
    for key, value in table.items():
        if key == base and dimensionless:
            found.append((key, value, ""))
        elif isinstance(key, str) and key.startswith(base + "_"):
            suffix = key[len(base) + 1 :]
            unit = _fs_unit(suffix)
            if unit is not None:
                found.append((key, value, unit))
            elif not is_none(value) and not _other_quantity(suffix):
                known = ", ".join(FASTSIM_UNITS)
                raise ParameterError(
                    key,
                    f"unknown unit {suffix!r} in the key (FASTSim's: {known}; or a unit pint "
                    "knows, e.g. inches)",
                    where,
                )
    if isinstance(table, SeenTable):
        table.seen.update(k for k, _, _ in found)
    found = [f for f in found if not is_none(f[1])]
    if len(found) > 1:
        keys = ", ".join(k for k, _, _ in found)
        raise ParameterError(base, f"give one unit variant, not several ({keys})", where)
    if not found:
        return None
    key, value, unit = found[0]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(key, f"expected a number, got {value!r}", where)
    if not math.isfinite(value):
        raise ParameterError(key, f"must be a finite number (got {value!r})", where)
    return f"{float(value)!r} {unit}".strip()


def show_quantity(quantity: str | None) -> str:
    """ "2124000000.0 J" -> "2.124e+09 J" (for messages)."""
    if not quantity:
        return str(quantity)
    number, _, unit = quantity.partition(" ")
    return f"{float(number):.4g} {unit}".strip()


def fs_table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key)
    if not isinstance(value, dict):
        raise ParameterError(key, "missing or not a table (a FASTSim 3 vehicle file has it)", where)
    return value


def _yaml_loader() -> Any:
    """PyYAML's safe loader that also reads an exponent without a dot (``1e5``) as a number, as
    YAML 1.2 and FASTSim's serde_yaml do (PyYAML's YAML 1.1 rules read it as the text "1e5")."""
    import re

    import yaml

    class Loader(yaml.SafeLoader):
        pass

    exponent = re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$")
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", exponent, list("-+0123456789"))
    return Loader


def read_fastsim(path_or_text: str | Path) -> tuple[dict[str, Any], str]:
    """Parsed YAML and the name of its origin (file name, or "FASTSim YAML text")."""
    import yaml

    text = str(path_or_text)
    if isinstance(path_or_text, Path) or ("\n" not in text and exists(text, file=True)):
        where = str(Path(text))
        text = read_text(text, "file")
    elif "\n" not in text and text.lower().endswith((".yaml", ".yml")):
        where = text
        text = read_text(text, "file")  # the one-line error of a missing file
    else:
        where = TEXT
    try:
        data = yaml.load(text, Loader=_yaml_loader())  # a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f", line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise ParameterError("yaml", f"not valid YAML: {problem}", f"{where}{line}") from None
    if not isinstance(data, dict) or "pt_type" not in data or "chassis" not in data:
        raise ParameterError(
            "pt_type", "not a FASTSim 3 vehicle file (needs the keys pt_type and chassis)", where
        )
    return _seen_tables(data), where
