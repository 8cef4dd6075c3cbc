"""The README's generated tables are what `pantors reproduce` computes now, to every printed
digit: scripts/readme_tables.py regenerates them (seed 0 and the spread over the same 50 seeds
the README states) and they must equal the README's blocks. 20-30 s on 2 cores."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from pantors.reports import reproduce

pytestmark = pytest.mark.slow  # tens of seconds: CI runs it with pytest -m slow

ROOT = Path(__file__).resolve().parents[2]


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("readme_tables",
                                                  ROOT / "scripts" / "readme_tables.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


tables = _script()


@pytest.fixture(scope="module")
def payload() -> dict[str, Any]:
    return tables.payload()  # type: ignore[no-any-return]


def test_the_readme_states_the_seeds_it_was_generated_with() -> None:
    text = (ROOT / "README.md").read_text()
    blocks = tables.current(text)
    assert set(blocks) == {"paper-ideal", "paper-en50367", "paper-realistic"}
    n = reproduce.SPREAD_SEEDS
    for name, body in blocks.items():
        assert f"seeds 0-{n - 1} ({n} seeds)" in body, name


def test_generated_blocks_match_the_readme(payload: dict[str, Any]) -> None:
    text = (ROOT / "README.md").read_text()
    new = tables.blocks(payload)
    old = tables.current(text)
    for name in new:
        assert old[name] == new[name], (
            f"README block {name!r} is out of date: run python scripts/readme_tables.py")
    assert tables.rewrite(text, new) == text


def test_from_a_metrics_json_gives_the_same_text(payload: dict[str, Any], tmp_path: Path
                                                 ) -> None:
    # What `pantors reproduce` writes (metrics_payload through json.dumps), read back.
    path = tmp_path / "metrics.json"
    path.write_text(json.dumps(payload, indent=2))
    readme = tmp_path / "README.md"
    readme.write_text((ROOT / "README.md").read_text())
    assert tables.main(["--metrics", str(path), "--readme", str(readme), "--check"]) == 0


def test_a_stale_block_is_caught_and_rewritten(payload: dict[str, Any], tmp_path: Path) -> None:
    readme = tmp_path / "README.md"
    readme.write_text((ROOT / "README.md").read_text().replace("| 21.45 |", "| 21.40 |", 1))
    path = tmp_path / "metrics.json"
    path.write_text(json.dumps(payload))
    assert tables.main(["--metrics", str(path), "--readme", str(readme), "--check"]) == 1
    assert tables.main(["--metrics", str(path), "--readme", str(readme)]) == 0
    assert readme.read_text() == (ROOT / "README.md").read_text()


def test_the_headline_quotes_the_tables(payload: dict[str, Any]) -> None:
    """The prose's headline: seed 0's adaptive std after the fault, the median and 5-95 %."""
    text = (ROOT / "README.md").read_text()
    after = "after fault [15, 20] s"
    seed0 = next(r for r in payload["rows"]
                 if r["controller"] == "adaptive FTC" and r["window"] == after)
    spread = next(r for r in payload["spread"]
                  if r["controller"] == "adaptive FTC" and r["window"] == after)
    s = [f"{spread[k]['std']:.1f}" for k in ("median", "p5", "p95")]
    head = re.search(r"\*\*One noise seed is one draw\.\*\*(.*?)\n\n", text, re.S)
    assert head is not None
    para = " ".join(head.group(1).split())
    assert f"({seed0['std']:.2f} N)" in para
    assert f"median is {s[0]} N (5-95 %: {s[1]}-{s[2]} N)" in para
