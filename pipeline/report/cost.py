"""The compute cost of the artifacts behind the report, as macros and a table:

  cost.py --out cost.tex ARTIFACT...

Walks the provenance chain from every ARTIFACT given (each artifact once) and reads the cost
record `<artifact>.cost` that run_stage writes beside every artifact it finishes
(src/fragsim/stagelib/stage_main.cpp write_cost_record: TOML lines stage, wall_s, cpu_s,
threads, cpu_model). Per stage: artifacts, how many have a record, wall and CPU time summed over
those, threads; the totals; the CPU model(s). An artifact without a record counts as "not
recorded": nothing is guessed. A resumed impact records only its last segment (stage_main.hpp).

Macros: \\fsCostArtifacts, \\fsCostRecorded (artifacts with a record), \\fsCostWall, \\fsCostCpu
(totals over the recorded ones, readable units), \\fsCostWallS, \\fsCostCpuS (seconds),
\\fsCostCpuModel, \\fsCostComplete (yes/no: every artifact recorded, none resumed),
\\fsCostResumed (records of resumed runs), \\fsCostTable (a table float, label tab:cost).
"""
import os
import tomllib

import texlib as t

# The pipeline's order (SPEC §2, §4, §5); other stages follow alphabetically.
ORDER = ["pack", "bond", "calibrate", "impact", "label", "fit"]


def read_cost(path):
    """The record beside `path` as a dict, or None when there is none. A record that does not
    parse or lacks a field fails naming the file (a damaged record is not "not recorded")."""
    cost = path + ".cost"
    if not os.path.exists(cost):
        return None
    try:
        with open(cost, "rb") as f:
            rec = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        t.fail(f"{cost}: cannot read the cost record ({e})")
    for key, kind in (("stage", str), ("wall_s", (int, float)), ("cpu_s", (int, float)), ("threads", int),
                      ("cpu_model", str)):
        if not isinstance(rec.get(key), kind):
            t.fail(f"{cost}: no valid '{key}' in the cost record")
    return rec


def main():
    def add(p):
        p.add_argument("artifacts", nargs="+", help="the artifacts the report uses (their chains are walked)")

    args = t.parse_args(__doc__, add)
    artifacts = t.chain(args.artifacts, args.root)
    per = {}
    models = set()
    for a in artifacts.values():
        rec = read_cost(a.path)
        s = per.setdefault(a.stage, {"n": 0, "recorded": 0, "resumed": 0, "wall": 0.0, "cpu": 0.0, "threads": set()})
        s["n"] += 1
        if rec is None:
            continue
        if rec["stage"] != a.stage:
            t.fail(f"{a.path}.cost: records stage '{rec['stage']}', the artifact's provenance says '{a.stage}'")
        s["recorded"] += 1
        s["resumed"] += "resumed_from_step" in rec  # its record covers the last segment only
        s["wall"] += float(rec["wall_s"])
        s["cpu"] += float(rec["cpu_s"])
        s["threads"].add(int(rec["threads"]))
        models.add(rec["cpu_model"])

    m = t.Macros("fragsim compute cost (pipeline/report/cost.py; do not edit). Names: docs/report.md.")
    n = sum(s["n"] for s in per.values())
    rec = sum(s["recorded"] for s in per.values())
    wall = sum(s["wall"] for s in per.values())
    cpu = sum(s["cpu"] for s in per.values())
    m.define("fsCostArtifacts", str(n))
    m.define("fsCostRecorded", str(rec))
    resumed = sum(s["resumed"] for s in per.values())
    m.define("fsCostResumed", str(resumed))
    # complete: every artifact has a record and none of them covers only the last segment of a
    # resumed run (then the sums are lower bounds)
    m.define("fsCostComplete", "yes" if rec == n and resumed == 0 else "no")
    m.define("fsCostWall", t.duration(wall) if rec else "not recorded")
    m.define("fsCostCpu", t.duration(cpu) if rec else "not recorded")
    m.define("fsCostWallS", t.num(wall) if rec else t.NA)
    m.define("fsCostCpuS", t.num(cpu) if rec else t.NA)
    m.define("fsCostCpuModel", "; ".join(t.tex_text(x) for x in sorted(models)) if models else "not recorded")

    def cells(s):
        if s["recorded"] == 0:
            return "not recorded & not recorded & --"
        th = sorted(s["threads"])
        threads = str(th[0]) if len(th) == 1 else f"{th[0]}--{th[-1]}"
        return f"{t.duration(s['wall'])} & {t.duration(s['cpu'])} & {threads}"

    stages = sorted(per, key=lambda x: (ORDER.index(x) if x in ORDER else len(ORDER), x))
    m.raw("\\newcommand{\\fsCostTable}{%")
    m.raw("\\begin{table}[tbp]\\centering\\small")
    m.raw("\\caption{Compute cost of the artifacts behind this report (their whole provenance chain), from the "
          "cost record each stage writes beside its artifact: wall and CPU time summed over the artifacts that have "
          "one (\\emph{recorded}); an artifact without a record is not guessed. A resumed impact records its last "
          "segment only (\\fsCostResumed{} of them here: the sums are then lower bounds). "
          "Machine: \\fsCostCpuModel.}\\label{tab:cost}")
    m.raw("\\begin{tabular}{lrrrrr}\\toprule")
    m.raw("stage & artifacts & recorded & wall time & CPU time & threads \\\\ \\midrule")
    for st in stages:
        s = per[st]
        m.raw(f"{t.tex_text(st)} & {s['n']} & {s['recorded']} & {cells(s)} \\\\")
    total = {"n": n, "recorded": rec, "wall": wall, "cpu": cpu,
             "threads": set().union(*(s["threads"] for s in per.values())) if per else set()}
    m.raw(f"\\midrule total & {n} & {rec} & {cells(total)} \\\\")
    m.raw("\\bottomrule\\end{tabular}\\end{table}}")
    m.write(args.out)


if __name__ == "__main__":
    main()
