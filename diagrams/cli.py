"""The ``heavyarm`` command line."""
from __future__ import annotations

import argparse
import sys


def _model(args) -> int:
    from diagrams.summary import model_summary
    print(model_summary())
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="heavyarm", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("model", help="print the arm model summary")
    m.set_defaults(func=_model)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
