"""Dump configs (dataclasses holding term functions) as readable YAML."""

from __future__ import annotations

import dataclasses
import enum
import inspect
from pathlib import Path
from typing import Any

import yaml


def to_plain(value: Any) -> Any:
    """Dataclasses, dicts, tuples and callables as plain YAML-able data (callables by name)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, enum.Enum):
        return value.name
    if inspect.isclass(value) or callable(value):
        return f"{getattr(value, '__module__', '?')}:{getattr(value, '__qualname__', repr(value))}"
    return value


def dump_yaml(path: Path, **sections: Any) -> Path:
    """Write ``sections`` to ``path`` without replacing a different file there.

    An identical file is kept as it is; a different one stays, and the config goes to the first
    free numbered sibling (``config_resume_model_290_2.yaml``). Returns the path that holds it.
    """
    text = yaml.safe_dump({k: to_plain(v) for k, v in sections.items()}, sort_keys=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    candidate, number = path, 1
    while candidate.exists():
        if candidate.read_text() == text:
            return candidate
        number += 1
        candidate = path.with_name(f"{path.stem}_{number}{path.suffix}")
    candidate.write_text(text)
    return candidate
