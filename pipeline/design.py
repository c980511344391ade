#!/usr/bin/python3
"""Prints the impact design (speeds, realizations, Weibull shapes, the two-part fit's speed) of a
scale as make variables.

Usage: design.py params/impact.toml params/scale/<scale>.toml [params/variants/<variant>.toml]
Reads [design] of impact.toml and the impact.design overrides of the scale file, then of the
variant file (tomllib, Python 3.11).

TWO_PART_SPEED is `two_part_speed_m_s` (the speed just above v_th whose two-part fit of F(m) the
report quotes, issue 15; fit --two-part-speed) when it is one of the speeds; when it is not (a
scale or variant that changed the speeds but not it) it is empty, with a note on stderr, and the
report says n/a.
"""
import sys
import tomllib


def main() -> int:
    base_path, override_paths = sys.argv[1], sys.argv[2:]
    with open(base_path, "rb") as f:
        design = dict(tomllib.load(f)["design"])
    origin = {}  # key -> the override file it came from
    for path in override_paths:
        with open(path, "rb") as f:
            override = tomllib.load(f).get("impact", {}).get("design", {})
        for key, value in override.items():
            if key not in design:
                print(f"{path}: key 'impact.design.{key}': not a key of {base_path} [design]", file=sys.stderr)
                return 1
            design[key] = value
            origin[key] = path
    def where(key):  # the file a value came from, for the messages
        return f"{origin[key]}: key 'impact.design.{key}'" if key in origin else f"{base_path}: key 'design.{key}'"

    for key in ("speeds_m_s", "realizations", "weibull_shapes", "two_part_speed_m_s"):
        if key not in design:
            print(f"{base_path}: key 'design.{key}': missing", file=sys.stderr)
            return 1
    speeds = design["speeds_m_s"]
    if (not isinstance(speeds, list) or not speeds
            or any(not isinstance(v, (int, float)) or v <= 0 for v in speeds)
            or any(b <= a for a, b in zip(speeds, speeds[1:]))):
        print(f"{where('speeds_m_s')}: expected distinct speeds > 0 in ascending order, "
              f"got {speeds!r}", file=sys.stderr)
        return 1
    n = design["realizations"]
    if not isinstance(n, int) or n < 1:
        print(f"{where('realizations')}: expected an integer >= 1, got {n!r}", file=sys.stderr)
        return 1
    shapes = design["weibull_shapes"]
    if (not isinstance(shapes, list) or not 1 <= len(shapes) <= 2
            or any(not isinstance(k, (int, float)) or k <= 0 for k in shapes)
            or len(set(shapes)) != len(shapes)):
        print(f"{where('weibull_shapes')}: expected one or two distinct shapes k > 0 "
              f"(the first is the report's main scan, the second its disorder comparison), got {shapes!r}",
              file=sys.stderr)
        return 1
    two_part = design["two_part_speed_m_s"]
    if not isinstance(two_part, (int, float)) or isinstance(two_part, bool) or two_part <= 0:
        print(f"{where('two_part_speed_m_s')}: expected a speed > 0 (m/s), got {two_part!r}", file=sys.stderr)
        return 1
    if two_part not in speeds:
        print(f"{where('two_part_speed_m_s')}: {two_part:g} m/s is not one of the design's speeds "
              f"{[float(v) for v in speeds]}: no two-part fit quoted (n/a in the report)", file=sys.stderr)
        two_part = None
    # Numbers as make words: 120.0 -> 120, 92.5 -> 92.5
    print("SPEEDS := " + " ".join(f"{v:g}" for v in speeds))
    print(f"REALIZATIONS := {n}")
    print("SHAPES := " + " ".join(f"{k:g}" for k in shapes))
    print("TWO_PART_SPEED := " + (f"{two_part:g}" if two_part is not None else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
