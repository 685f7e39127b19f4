"""Generate a watchtower layout for gd1 maps (city_rescue.cameras.tower_layout).

    tower_layout MAP.yaml [MAP.yaml ...] [--out FILE | --out-dir DIR]

Writes config/watchtowers/<map>.yaml-format files (default: next to nothing, printed
to stdout for one map) and prints each map's coverage (towers, road tiles seen by one
and by two towers, lane centre points seen). The demo and the scenarios call the same
code themselves for a map that has no tower file.
"""
import argparse
import os
import sys

from city_rescue.cameras.tower_layout import generate_layout, layout_yaml
from city_rescue.common.city_map import load_maps


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("maps", nargs="+", help="gd1 map files")
    parser.add_argument("--out", help="output file (one map only)")
    parser.add_argument("--out-dir", help="write DIR/<map name>.yaml for every map")
    args = parser.parse_args()
    if args.out and len(args.maps) > 1:
        parser.error("--out takes one map; use --out-dir for several")
    status = 0
    for path, city_map, error in load_maps(args.maps):
        if error is not None:
            print("tower_layout: %s" % error, file=sys.stderr)
            status = 1
            continue
        config, cover = generate_layout(city_map)
        if not len(config):
            print("tower_layout: %s: no road tile, no tower to place" % path, file=sys.stderr)
            status = 1
            continue
        text = layout_yaml(config, cover, path)
        out = args.out or (os.path.join(args.out_dir, city_map.name + ".yaml") if args.out_dir else None)
        if out is None:
            sys.stdout.write(text)
        else:
            with open(out, "w") as stream:
                stream.write(text)
        print("%s: %s%s" % (city_map.name, cover.summary(), " -> %s" % out if out else ""),
              file=sys.stderr if out is None else sys.stdout)
    return status


if __name__ == "__main__":
    sys.exit(main())
