"""The `pantors` command."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `pantors`."""
    parser = argparse.ArgumentParser(prog="pantors", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="run Section 4 of the paper with baselines; write "
                         "figures and a metrics table")
    rep.add_argument("--out", type=Path, default=Path("reproduce-out"),
                     help="output directory (default: ./reproduce-out)")
    rep.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    rep.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    args = parser.parse_args(argv)

    if args.command == "reproduce":
        from .reproduce import markdown_table, reproduce

        print("pantors reproduce: LMI design and 4 runs of 20 s (adaptive FTC, passive, fixed "
              "LMI gain, PI) ...", flush=True)
        rep_out = reproduce(args.out, seed=args.seed, progress=not args.no_progress)
        print(markdown_table(rep_out.rows))
        print(f"\nwrote {len(rep_out.files)} files to {args.out}/ in {rep_out.seconds:.1f} s:")
        for f in rep_out.files:
            print(f"  {f}")
        return 0
    return 2  # pragma: no cover - argparse enforces the subcommand


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
