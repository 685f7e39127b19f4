"""city_map: check, query and draw Duckietown gd1 city maps (the City Rescue map model).

  city_map check FILE...                   one line per map; exit 1 if any map is invalid
  city_map query FILE X Y [--heading DEG]  one JSON object for the position (x, y) in metres
  city_map query FILE --batch              lines "X Y [HEADING]" on stdin -> one JSON object per line
  city_map render FILE -o OUT.png          picture: tiles by kind, lane centre lines, floor tags

Frame: origin at the map's south-west corner, x east, y north, headings in degrees
counter-clockwise from +x. JSON object:
  {"tile": [i, j] | null, "kind": str | null, "on_road": bool,
   "ideal_position": [x, y] | null, "ideal_heading": float | null}
"""
import argparse
import json
import math
import sys

from city_rescue.common.city_map import ROAD_KINDS, CityMap, MapError, load_maps

BATCH_HELP = """\
--batch reads lines "X Y" or "X Y HEADING" (whitespace separated numbers) from stdin and
prints exactly one JSON object per input line, in order, flushed after each line. A line
that is blank, has fewer than 2 or more than 3 fields, or holds a value that is not a
finite number prints an error naming the line number on stderr and the off-map object
{"tile": null, "kind": null, "on_road": false, "ideal_position": null,
"ideal_heading": null} on stdout, so output line N always answers input line N; the exit
status is then 1 (0 when every line parsed)."""

NULL_ANSWER = {"tile": None, "kind": None, "on_road": False,
               "ideal_position": None, "ideal_heading": None}


def main(argv=None):
    args = _parser().parse_args(argv)
    return args.run(args)


def _parser():
    parser = argparse.ArgumentParser(
        prog="city_map", description=__doc__,
        epilog="Maps: duckietown-world gd1 YAML (tiles, tile_size, optional objects).",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    check = commands.add_parser("check", help="validate maps and summarise their tiles")
    check.add_argument("files", nargs="+", metavar="FILE")
    check.set_defaults(run=_check)

    query = commands.add_parser(
        "query", help="ideal pose for a position (or many with --batch)",
        epilog=BATCH_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    query.add_argument("file", metavar="FILE")
    query.add_argument("x", nargs="?", type=float, metavar="X", help="metres east")
    query.add_argument("y", nargs="?", type=float, metavar="Y", help="metres north")
    query.add_argument("--heading", type=float, metavar="DEG",
                       help="bot heading in degrees (needed off the road for the backwards search)")
    query.add_argument("--batch", action="store_true", help="read X Y [HEADING] lines on stdin")
    query.set_defaults(run=_query)

    render = commands.add_parser("render", help="write a PNG picture of the map")
    render.add_argument("file", metavar="FILE")
    render.add_argument("-o", "--output", required=True, metavar="OUT.png")
    render.add_argument("--pixels-per-tile", type=int, default=150, metavar="N")
    render.set_defaults(run=_render)
    return parser


def _check(args):
    status = 0
    for path, city_map, error in load_maps(args.files):
        if error is not None:
            print("INVALID %s" % error, file=sys.stderr)
            status = 1
        else:
            print("OK %s" % _summary(path, city_map))
    return status


def _summary(path, city_map):
    counts = city_map.kind_counts()
    road = sum(n for kind, n in counts.items() if kind in ROAD_KINDS)
    kinds = ", ".join("%s %d" % (kind, counts[kind]) for kind in sorted(counts))
    return "%s: %d x %d tiles of %.3f m (%.3f x %.3f m); %d road, %d other; %s; %d floor tags" % (
        path, city_map.width, city_map.height, city_map.tile_size,
        city_map.width * city_map.tile_size, city_map.height * city_map.tile_size,
        road, city_map.width * city_map.height - road, kinds, len(city_map.floor_tags))


def _query(args):
    city_map = _load_or_exit(args.file)
    if args.batch:
        if args.x is not None:
            sys.exit("city_map query: give either X Y or --batch, not both")
        return _batch(city_map, sys.stdin, sys.stdout)
    if args.x is None or args.y is None:
        sys.exit("city_map query: X and Y are required without --batch")
    print(json.dumps(city_map.query(args.x, args.y, args.heading)))
    return 0


def _batch(city_map, lines, out):
    status = 0
    for number, line in enumerate(lines, start=1):
        values = _parse_batch_line(line)
        if values is None:
            print("city_map query --batch: line %d: expected 'X Y [HEADING]' numbers, got %r"
                  % (number, line.rstrip("\n")), file=sys.stderr)
            answer, status = NULL_ANSWER, 1
        else:
            answer = city_map.query(*values)
        out.write(json.dumps(answer) + "\n")
        out.flush()
    return status


def _parse_batch_line(line):
    fields = line.split()
    if len(fields) not in (2, 3):
        return None
    try:
        values = [float(field) for field in fields]
    except ValueError:
        return None
    if not all(math.isfinite(v) for v in values):
        return None
    return values[0], values[1], (values[2] if len(values) == 3 else None)


def _render(args):
    from city_rescue.monitoring.map_render import write_png   # OpenCV only for this sub-command

    city_map = _load_or_exit(args.file)
    try:
        write_png(city_map, args.output, args.pixels_per_tile)
    except OSError as error:
        sys.exit("city_map render: %s" % error)
    print("wrote %s (%s)" % (args.output, city_map.name))
    return 0


def _load_or_exit(path):
    try:
        return CityMap.load(path)
    except MapError as error:
        sys.exit("city_map: invalid map %s" % error)
