"""Reading a spec: TOML file (or dict) -> validated :class:`Spec`, and errors as one line per problem.

Spec layer, the edge of the toolkit: nothing past here sees a file or a unit string.
Files are read defensively (regular files only, at most 1 MB, nesting and list
lengths capped) so that no input makes the loader hang or run out of memory.
"""

from __future__ import annotations

import os
import stat
import tomllib
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from sea_design.spec.errors import SpecError, did_you_mean, kind_of, quote
from sea_design.spec.model import Spec

#: Largest spec or scenario file read [bytes]; the reference spec is about 12 kB.
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of tables and arrays; the spec format needs 3 ([[mri.fastener]] items).
MAX_DEPTH = 8
#: Longest array in a file; the model's own caps (fasteners, references, phases) are smaller.
MAX_ARRAY_ITEMS = 1000
_UTF8_BOM = b"\xef\xbb\xbf"


def read_toml(path: str | Path, kind: str = "spec") -> dict[str, Any]:
    """The table of a TOML file, read defensively; raises SpecError naming the file.

    Refuses folders, devices and pipes (``/dev/zero``, a FIFO) before reading, reads at
    most :data:`MAX_FILE_BYTES`, accepts a UTF-8 byte-order mark, and caps nesting and
    array lengths (:func:`check_shape`).
    """
    p = Path(path)
    raw = _read_regular_file(p, kind)
    raw = raw.removeprefix(_UTF8_BOM)
    if not raw.strip():
        raise SpecError(f"{p}: the file is empty; expected a TOML {kind} (see specs/ for an example)")
    if b"\x00" in raw:
        raise SpecError(f"{p}: binary file, expected a TOML text {kind}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpecError(f"{p}: not UTF-8 text (byte {err.start}); expected a TOML {kind}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SpecError(f"{p}: TOML syntax error: {err}") from None
    except RecursionError:
        raise SpecError(f"{p}: arrays or inline tables nested too deep (a {kind} needs at most {MAX_DEPTH})") from None
    except ValueError as err:  # tomllib: an integer of more than 4300 digits
        raise SpecError(f"{p}: cannot read a value ({' '.join(str(err).split()[:12])})") from None
    check_shape(data, str(p))
    return data


def read_data_file(path: str | Path, model: type[BaseModel], what: str) -> Any:
    """A data file of the toolkit's (TOML: the motor catalogue, the published modules) validated as ``model``;
    a file that cannot be read, or does not validate, is a SpecError naming the file (``what`` says what it
    holds)."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise SpecError(f"{p}: cannot read {what}: {err}") from None
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise SpecError(format_validation_error(err, str(p), model)) from None


def read_json(path: Path, missing: str) -> Any:
    """Another command's JSON output (a study's summary, a design's candidates, a mesh manifest).

    ``missing``: the SpecError's message when ``path`` is not a file; invalid JSON is a SpecError naming it.
    """
    import json

    if not path.is_file():
        raise SpecError(missing)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise SpecError(f"{path}: not valid JSON ({err})") from None


def _read_regular_file(p: Path, kind: str) -> bytes:
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)  # O_NONBLOCK: opening a FIFO must not wait for a writer
    except FileNotFoundError:
        raise SpecError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise SpecError(f"{p}: is a folder, expected a {kind} file (.toml)") from None
    except OSError as err:
        raise SpecError(f"{p}: cannot open ({err.strerror})") from None
    info = os.fstat(fd)
    problem = ("is a folder, expected a {kind} file (.toml)" if stat.S_ISDIR(info.st_mode) else
               "not a regular file (a device, pipe or socket); expected a TOML {kind} file"
               if not stat.S_ISREG(info.st_mode) else
               f"{info.st_size} bytes; a {{kind}} file is at most {MAX_FILE_BYTES // 1000} kB"
               if info.st_size > MAX_FILE_BYTES else None)
    if problem:
        os.close(fd)
        raise SpecError(f"{p}: " + problem.format(kind=kind))
    with os.fdopen(fd, "rb") as f:
        try:
            raw = f.read(MAX_FILE_BYTES + 1)
        except OSError as err:
            raise SpecError(f"{p}: cannot read ({err.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:  # it grew while being read
        raise SpecError(f"{p}: more than {MAX_FILE_BYTES // 1000} kB; a {kind} file is at most that")
    return raw


def check_shape(data: Any, source: str) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and arrays longer than :data:`MAX_ARRAY_ITEMS`.

    Iterative (no recursion), linear in the size of ``data``; runs before validation so that
    pydantic never walks a pathological structure.
    """
    stack: list[tuple[Any, tuple[Any, ...]]] = [(data, ())]
    while stack:
        node, loc = stack.pop()
        if len(loc) > MAX_DEPTH:
            raise SpecError(f"{source}: {_loc(loc[:MAX_DEPTH])}...: nested more than {MAX_DEPTH} tables or arrays deep")
        if isinstance(node, dict):
            stack.extend((v, (*loc, k)) for k, v in node.items())
        elif isinstance(node, list):
            if len(node) > MAX_ARRAY_ITEMS:
                raise SpecError(f"{source}: {_loc(loc)}: an array of {len(node)} items; at most {MAX_ARRAY_ITEMS}")
            stack.extend((v, (*loc, i)) for i, v in enumerate(node))


def _loc(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) if len(str(p)) <= 40 else quote(str(p)) for p in loc)


def format_validation_error(err: ValidationError, source: str, model: type[BaseModel] = Spec) -> str:
    """One line per problem: 'FILE: section.field: message (got VALUE)'; ``model`` gives the known keys."""
    lines = []
    for e in err.errors():
        loc = _loc(e["loc"])
        msg = e["msg"]
        for prefix in ("Value error, ", "Assertion failed, "):
            msg = msg.removeprefix(prefix)
        kind = e["type"]
        if kind == "missing":
            msg = _missing(model, e["loc"])
        elif kind == "extra_forbidden":
            msg = "unknown key (not part of the format)" + _suggestion(model, e["loc"])
        elif "input" in e and kind != "value_error" and not isinstance(e["input"], dict):
            msg = f"{_expected(kind, msg, model, e['loc'])}, got {quote(e['input'])} ({kind_of(e['input'])})"
        lines.append(f"{source}: {loc + ': ' if loc else ''}{msg}")
    return "\n".join(lines)


#: pydantic's type errors, in a designer's words.
_EXPECTED = {"string_type": "expected text in quotes", "int_type": "expected a whole number",
             "int_parsing": "expected a whole number", "int_from_float": "expected a whole number",
             "float_type": "expected a number", "float_parsing": "expected a number",
             "bool_type": "expected true or false", "bool_parsing": "expected true or false",
             "list_type": "expected an array [...]", "dict_type": "expected a table",
             "model_type": "expected a table", "model_attributes_type": "expected a table"}


def _expected(kind: str, msg: str, model: type[BaseModel], loc: tuple[Any, ...]) -> str:
    """'expected text in quotes (Published value with its unit, e.g. ...)' for a type error, else pydantic's
    message with 'Input should be' as 'expected'."""
    if kind not in _EXPECTED:
        return msg.replace("Input should be", "expected", 1)
    parent = _model_at(model, loc[:-1]) if loc else None
    field = parent.model_fields.get(loc[-1]) if parent is not None and isinstance(loc[-1], str) else None
    hint = f" ({field.description.rstrip('.')})" if field is not None and field.description else ""
    return _EXPECTED[kind] + hint


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def _model_at(model: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The section model at ``loc`` (list indices skipped), or None where ``loc`` leaves the models."""
    current: type[BaseModel] | None = model
    for part in loc:
        if isinstance(part, int):
            continue
        field = current.model_fields.get(part) if current else None
        if field is None:
            return None
        current = _model_in(field.annotation)
    return current


def _suggestion(model: type[BaseModel], loc: tuple[Any, ...]) -> str:
    parent = _model_at(model, loc[:-1])
    if parent is None or not isinstance(loc[-1], str):
        return ""
    return did_you_mean(loc[-1], parent.model_fields)


def _missing(model: type[BaseModel], loc: tuple[Any, ...]) -> str:
    parent = _model_at(model, loc[:-1])
    field = parent.model_fields.get(loc[-1]) if parent is not None and isinstance(loc[-1], str) else None
    if field is not None and _model_in(field.annotation) is not None and len(loc) == 1:
        return f"required section [{loc[-1]}] is missing"
    names = [str(p) for p in loc[:-1] if not isinstance(p, int)]
    entries = "".join(f" entry {p}" for p in loc[:-1] if isinstance(p, int))
    where = _loc(tuple(names))
    return f"required field is missing from section [{where}]{entries}" if where else "required field is missing"


def spec_from_dict(data: dict[str, Any], source: str = "<dict>") -> Spec:
    """Validate a dict (as read from TOML) into a Spec; raises SpecError."""
    if not isinstance(data, dict):
        raise SpecError(f"{source}: expected a table of spec sections, got {type(data).__name__}")
    check_shape(data, source)
    if "gearbox" not in data and ("phase" in data or "load" in data):
        raise SpecError(f"{source}: this is a scenario, not a spec (it has [load] / [[phase]] and no [gearbox]); "
                        "pass it with --scenario")
    try:
        return Spec.model_validate(data)
    except ValidationError as err:
        raise SpecError(format_validation_error(err, source)) from None
    except RecursionError:
        raise SpecError(f"{source}: nested too deep to read") from None


def load_spec(path: str | Path | dict[str, Any]) -> Spec:
    """Read a spec from a TOML file (or a dict) and validate it; raises SpecError.

    >>> spec = load_spec(reference_spec_path())
    >>> spec.gearbox.ring_teeth
    42
    """
    if isinstance(path, dict):
        return spec_from_dict(path)
    data = read_toml(path, "spec")
    if is_requirements(data):
        raise SpecError(f"{path}: this is a requirements file ([design], no [gearbox]), not a spec: give it to "
                        "`sea design REQUIREMENTS --out DIR` or `sea init REQUIREMENTS --out FILE`, "
                        "which write a spec")
    return spec_from_dict(data, str(path))


def is_requirements(data: dict[str, Any]) -> bool:
    """A requirements file (`sea design`'s input) rather than a spec: a [design] table and no [gearbox]."""
    return isinstance(data.get("design"), dict) and "gearbox" not in data


def is_spec(data: dict[str, Any]) -> bool:
    """A spec rather than a requirements file: a [gearbox] table and no [design]."""
    return isinstance(data.get("gearbox"), dict) and "design" not in data


def spec_hash(spec: Spec) -> str:
    """A fingerprint of the spec's validated content: 'sha256:' and the first 16 hex digits.

    Taken over the model's values in SI (sorted JSON), so comments, layout and the way a unit is written
    ("0.9 mm" or "0.0009 m") do not change it, and any value that does change it. A study's summary.json
    and a mesh manifest carry it, so that `sea report --study / --cad` can tell a folder of another spec
    that happens to share the name.

    >>> spec_hash(load_spec(reference_spec_path())) == spec_hash(load_spec(reference_spec_path()))
    True
    """
    import hashlib
    import json

    text = json.dumps(spec.model_dump(mode="json"), sort_keys=True, allow_nan=False, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def reference_spec_path() -> Path:
    """Path of the bundled reference spec (He et al. 2026, wrist joint), in the checkout's specs/."""
    return Path(__file__).resolve().parents[2] / "specs" / "he2026_wrist.toml"


def spec_json_schema() -> dict[str, Any]:
    """JSON Schema of the spec format, for editor completion."""
    schema = Spec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "sea-design spec, format 1"
    return schema
