"""config/README.md describes every section and key of the config schema."""

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_config_readme_names_every_schema_key():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    text = (ROOT / "config" / "README.md").read_text()
    missing = []
    for name, node in schema["properties"].items():
        if f"`{name}`" not in text:
            missing.append(name)
        for sub in node.get("properties", {}):
            if f"`{sub}`" not in text:
                missing.append(f"{name}.{sub}")
    assert not missing, f"config/README.md does not describe: {missing}"
