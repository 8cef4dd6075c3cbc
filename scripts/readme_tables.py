"""Rewrites README.md's generated tables from `pantors reproduce`'s metrics.json.

    python scripts/readme_tables.py                      # run the metrics (no figures), rewrite
    python scripts/readme_tables.py --metrics DIR/metrics.json   # from a `pantors reproduce` run
    python scripts/readme_tables.py --check              # exit 1 if README.md is out of date

Each table sits between `<!-- BEGIN generated: NAME -->` and `<!-- END generated: NAME -->`;
everything between the two markers is replaced. Without --metrics the script computes what
`pantors reproduce` writes to metrics.json (seed 0, the seed spread over
`reproduce.SPREAD_SEEDS` seeds) in this process, without the figures; the payload goes through
JSON either way, so both give the same text. tests/api/test_readme_tables.py checks the README.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

README = Path(__file__).resolve().parents[1] / "README.md"
MARK = re.compile(r"(<!-- BEGIN generated: (?P<name>[\w-]+) -->\n)(?P<body>.*?)"
                  r"(<!-- END generated: (?P=name) -->)", re.S)

#: The README's columns: metrics.json key, header.
IDEAL_COLUMNS = (("mean", "mean"), ("std", "std"), ("min", "min"), ("max", "max"),
                 ("loss_of_contact_pct", "loss of contact [%]"), ("u_rms", "u RMS"),
                 ("delivered_rms", "delivered RMS"))
LIMITED_COLUMNS = (("mean", "mean"), ("std", "std"),
                   ("loss_of_contact_pct", "loss of contact [%]"),
                   ("limited_pct", "actuator limited [%]"), ("u_rms", "u RMS"))


def payload(seed: int = 0, seeds: int | None = None) -> dict[str, Any]:
    """What `pantors reproduce --seed SEED --seeds SEEDS` writes to metrics.json (no figures),
    through JSON as the file holds it."""
    from pantors.reports import reproduce

    n = reproduce.SPREAD_SEEDS if seeds is None else seeds
    results, limited = reproduce.paper_results(seed)
    data = reproduce.metrics_payload(results, limited, seed, n)
    return json.loads(json.dumps(data))  # type: ignore[no-any-return]


def _window(w: str) -> str:
    """'after fault [15, 20] s' -> '15-20 s (after the fault)'."""
    m = re.fullmatch(r"(before|after) fault \[(\S+), (\S+)\] s", w)
    return f"{m[2]}-{m[3]} s ({m[1]} the fault)" if m else w


def _cell(v: float | None, digits: int) -> str:
    return "diverged" if v is None else f"{v:.{digits}f}"


def _spread_cell(r: dict[str, Any], c: str) -> str:
    if r["median"][c] is None:
        return "diverged"
    return f"{r['median'][c]:.1f} [{r['p5'][c]:.1f}, {r['p95'][c]:.1f}]"


def _seeds(data: dict[str, Any]) -> str:
    s = data["spread_seeds"]
    return f"seeds {s['first']}-{s['first'] + s['count'] - 1} ({s['count']} seeds)"


def _tables(rows: list[dict[str, Any]], spread: list[dict[str, Any]],
            columns: tuple[tuple[str, str], ...], keep: Callable[[dict[str, Any]], bool]
            ) -> tuple[str, str]:
    units = [h if "[" in h else f"{h} [N]" for _, h in columns]
    head = "| controller | window | " + " | ".join(units) + " |\n|" + "---|" * (len(units) + 2)
    one = [f"| {r['controller']} | {_window(r['window'])} | "
           + " | ".join(_cell(r[c], 2) for c, _ in columns) + " |" for r in rows if keep(r)]
    many = [f"| {r['controller']} | {_window(r['window'])} | "
            + " | ".join(_spread_cell(r, c) for c, _ in columns) + " |"
            for r in spread if keep(r)]
    return head + "\n" + "\n".join(one), head + "\n" + "\n".join(many)


def blocks(data: dict[str, Any]) -> dict[str, str]:
    """Each generated block's text, from a metrics.json payload."""
    seed = data["seed"]
    lim = data["realistic_actuator"]
    out = {}
    one, many = _tables(data["rows"], data["spread"], IDEAL_COLUMNS, lambda r: True)
    out["paper-ideal"] = (
        f"Seed {seed}, forces in N:\n\n{one}\n\n"
        f"Median [5 %, 95 %] over noise {_seeds(data)}, through `batch_metrics`:\n\n{many}\n")
    after = lambda r: r["window"].startswith("after")  # noqa: E731
    one, many = _tables(lim["rows"], lim["spread"], LIMITED_COLUMNS, after)
    out["paper-realistic"] = (
        f"Seed {seed}:\n\n{one}\n\n"
        f"Median [5 %, 95 %] over noise {_seeds(data)}, through `batch_metrics`:\n\n{many}\n")
    lines = ["| controller | sigma [N], seed " + str(seed) + " | sigma [N], median [5 %, 95 %] "
             "| mean - 3 sigma [N], median [5 %, 95 %] | seeds passing all three criteria | "
             "seeds recovered to +/-10 N (span-averaged) |", "|---|---|---|---|---|---|"]
    sigma = {r["controller"]: r for r in data.get("en50367", [])}
    for r in data["trace_spread"]:
        n_ok = r["seeds"] - r["diverged"]
        all_pass = min(r["passed"]) if r["passed"] else 0
        s0 = sigma.get(r["controller"], {}).get("sigma")
        lines.append(f"| {r['controller']} | {_cell(s0, 1)} | {_spread_cell(r, 'sigma')} | "
                     f"{_spread_cell(r, 'mean_minus_3sigma')} | {all_pass} of {n_ok} | "
                     f"{r['recovery']['recovered']} of {r['seeds']} |")
    out["paper-en50367"] = (f"Low-passed at 20 Hz, 15-20 s, over noise {_seeds(data)}, "
                            "through `simulate`:\n\n" + "\n".join(lines) + "\n")
    return out


#: Generated blocks that another tool writes, left as they are here: the sampling study's
#: answer (``pantors study sampling --seeds 5``; tests/api/test_samplingstudy.py checks it).
OTHER_BLOCKS = frozenset({"sampling"})


def rewrite(text: str, new: dict[str, str]) -> str:
    """`text` with every generated block of this script replaced; a block in `new` with no
    marker, or a marker (outside ``OTHER_BLOCKS``) with no block, is an error."""
    found = {m["name"] for m in MARK.finditer(text)} - OTHER_BLOCKS
    if found != set(new):
        raise SystemExit(f"README markers {sorted(found)} != generated blocks {sorted(new)}")
    return MARK.sub(lambda m: m[0] if m["name"] in OTHER_BLOCKS
                    else m[1] + new[m["name"]] + m[4], text)


def current(text: str) -> dict[str, str]:
    """The README's generated blocks of this script as they stand."""
    return {m["name"]: m["body"] for m in MARK.finditer(text) if m["name"] not in OTHER_BLOCKS}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--metrics", type=Path, help="metrics.json of a `pantors reproduce` run")
    ap.add_argument("--readme", type=Path, default=README)
    ap.add_argument("--check", action="store_true", help="only check; exit 1 if out of date")
    args = ap.parse_args(argv)
    data = json.loads(args.metrics.read_text()) if args.metrics else payload()
    if "spread" not in data:
        raise SystemExit("metrics.json has no seed spread: run `pantors reproduce --seeds 50`")
    text = args.readme.read_text()
    new = rewrite(text, blocks(data))
    if args.check:
        if new != text:
            print(f"{args.readme}: generated tables out of date; run {sys.argv[0]}")
            return 1
        return 0
    args.readme.write_text(new)
    print(f"rewrote {len(current(new))} blocks in {args.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
