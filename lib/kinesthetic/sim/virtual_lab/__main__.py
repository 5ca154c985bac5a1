"""``python -m kinesthetic.sim.virtual_lab [NAME ...] [--out DIR]`` — regenerate simulated datasets.

``--unpublished NAME`` prints the dataset's unpublished simulator parameters (JSON);
``NAME --out DIR --physics JSON`` writes a sensitivity sample with other values of them.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from kinesthetic.sim.virtual_lab import DATASETS, generate, unpublished


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("names", nargs="*", help=f"datasets (default: all of {sorted(DATASETS)})")
    parser.add_argument("--out", type=Path, default=None, help="parent folder (default data/raw)")
    parser.add_argument("--physics", type=json.loads, help="JSON {parameter: value} (one NAME)")
    parser.add_argument("--unpublished", metavar="NAME", help="print NAME's unpublished parameters")
    args = parser.parse_args()
    if args.unpublished:
        print(json.dumps(unpublished(args.unpublished)))
        return
    if args.physics and (len(args.names) != 1 or args.out is None):
        parser.error("--physics needs exactly one NAME and --out")
    for name in args.names or sorted(DATASETS):
        out = args.out / name if args.out else None
        for path in generate(name, out, physics=args.physics):
            print(path)


if __name__ == "__main__":
    main()
