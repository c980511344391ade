#!/usr/bin/python3
"""Prints the impact design (speeds, realizations) of a scale as make variables.

Usage: design.py params/impact.toml params/scale/<scale>.toml
Reads [design] of impact.toml and the scale file's impact.design overrides (tomllib, Python 3.11).
"""
import sys
import tomllib


def main() -> int:
    base_path, scale_path = sys.argv[1], sys.argv[2]
    with open(base_path, "rb") as f:
        design = dict(tomllib.load(f)["design"])
    with open(scale_path, "rb") as f:
        override = tomllib.load(f).get("impact", {}).get("design", {})
    for key, value in override.items():
        if key not in design:
            print(f"{scale_path}: key 'impact.design.{key}': not a key of {base_path} [design]", file=sys.stderr)
            return 1
        design[key] = value
    speeds = design["speeds_m_s"]
    if not speeds or any(not isinstance(v, (int, float)) or v <= 0 for v in speeds):
        print(f"{base_path}: key 'design.speeds_m_s': expected a list of speeds > 0", file=sys.stderr)
        return 1
    n = design["realizations"]
    if not isinstance(n, int) or n < 1:
        print(f"{base_path}: key 'design.realizations': expected an integer >= 1, got {n!r}", file=sys.stderr)
        return 1
    # Speeds as make words: 120.0 -> 120, 92.5 -> 92.5
    words = [f"{v:g}" for v in speeds]
    print("SPEEDS := " + " ".join(words))
    print(f"REALIZATIONS := {n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
