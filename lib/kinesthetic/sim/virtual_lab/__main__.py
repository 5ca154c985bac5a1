"""``python -m kinesthetic.sim.virtual_lab [NAME ...] [--out DIR]`` — regenerate simulated datasets."""

from __future__ import annotations

import argparse
from pathlib import Path

from kinesthetic.sim.virtual_lab import DATASETS, generate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("names", nargs="*", help=f"datasets (default: all of {sorted(DATASETS)})")
    parser.add_argument("--out", type=Path, default=None, help="parent folder (default data/raw)")
    args = parser.parse_args()
    for name in args.names or sorted(DATASETS):
        out = args.out / name if args.out else None
        for path in generate(name, out):
            print(path)


if __name__ == "__main__":
    main()
