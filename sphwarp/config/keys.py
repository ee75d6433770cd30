"""Schema walks behind the "unknown key" messages of sphwarp's and calib's config loaders.

Pydantic only (no Warp, no NumPy): calib's config imports it without loading the solver.
"""

from __future__ import annotations

import difflib
import typing
from typing import Sequence

from pydantic import BaseModel


def models_of(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation can hold (through Optional, list, dict, Union, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in models_of(arg)]


def known_keys(root: type[BaseModel], loc: Sequence, union_tags: Sequence[str] = ()) -> list[str]:
    """The keys known where the last part of `loc` (a pydantic error location under `root`) sits, sorted.
    List indices are skipped; a part in `union_tags` (a discriminated union's tag) keeps the members whose
    `type` defaults to it; a dict key keeps the model of the dict's values."""
    models: list[type[BaseModel]] = [root]
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        if part in union_tags:
            tagged = [m for m in models if m.model_fields.get("type") and m.model_fields["type"].default == part]
            models = tagged or models
            continue
        fields = [m.model_fields[part] for m in models if part in m.model_fields]
        models = [m for f in fields for m in models_of(f.annotation)] or models
    return sorted({name for m in models for name in m.model_fields})


def close_key(key, known: Sequence[str]) -> str | None:
    """The known key closest in spelling to `key` (None if none is close)."""
    match = difflib.get_close_matches(str(key), list(known), n=1, cutoff=0.6)
    return match[0] if match else None
