"""The pipeline's config schema with what the package knows filled in.

``workflow/schemas/config.schema.yaml`` documents every key; the names it cannot know
without the package (the registered DEM engines, the conductance laws each engine can
represent and its default, the material presets) are filled in here, so the schema, the
CLI and the pipeline derive them from one place (``analysis.dem.engines.REGISTRY``,
``analysis.materials.MATERIALS``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from analysis.dem.engines import ENGINES, REGISTRY
from analysis.materials import MATERIALS


def config_schema(source: Path) -> dict[str, Any]:
    """The schema at ``source`` with the engines (those that model friction for
    ``random.friction.engine``), their laws and the materials filled in."""
    schema = yaml.safe_load(Path(source).read_text())
    schema["properties"]["material"]["enum"] = list(MATERIALS)
    dem = schema["properties"]["dem"]["properties"]
    dem["engines"]["items"]["enum"] = list(ENGINES)
    dem["engines"]["maxItems"] = len(ENGINES)
    dem["engines"]["default"] = [n for n, e in REGISTRY.items() if e.in_default_pipeline]
    random_dem = schema["properties"]["random"]["properties"]["dem"]["properties"]
    random_dem["engines"]["items"]["enum"] = list(ENGINES)
    random_dem["engines"]["maxItems"] = len(ENGINES)
    friction = schema["properties"]["random"]["properties"]["friction"]["properties"]
    friction["engine"]["enum"] = [n for n, e in REGISTRY.items() if e.friction]
    dem["conductance"]["properties"] = {
        name: {
            "description": f"Conductance law of the {engine.label} cases.",
            "type": "string",
            "enum": list(engine.laws),
            "default": engine.law,
        }
        for name, engine in REGISTRY.items()
    }
    return schema


def write_config_schema(source: Path, target: Path) -> Path:
    """``config_schema(source)`` written to ``target`` atomically (concurrent runs agree)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(yaml.safe_dump(config_schema(source), allow_unicode=True))
    tmp.replace(target)
    return target
