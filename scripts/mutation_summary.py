"""Per-module table of the last mutmut run (scripts/mutation --summary).

Reads mutmut's result files (mutants/**/*.py.meta) and the equivalent mutants listed in
docs/testing.md (backquoted names ending in ``__mutmut_<n>`` in its section "Equivalent
mutants"; survivors named elsewhere in the file are not equivalent), and the fresh-process
reruns of scripts/mutation_fresh.py (a survivor killed there counts as killed; column
"fresh"). The score of a module is killed / (tested - equivalent); a mutant no test
covers counts as a survivor. Where only a seeded random sample of a module's slowest
mutants was run (mutants/sample-plan.json), an estimate for the whole module follows.
"""

from __future__ import annotations

import json
import re
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KILLED = {1, 3, 24, -24, 36, 37, 152, 255, -9, -11}   # killed, timeout, type check, crash
SURVIVED = {0}
NO_TESTS = {5, 33}


def equivalents() -> set[str]:
    doc = ROOT / "docs" / "testing.md"
    if not doc.exists():
        return set()
    text = doc.read_text(encoding="utf-8")
    # only the section of equivalent mutants: survivors named elsewhere are not equivalent
    start = text.find("### Equivalent mutants")
    end = text.find("Not equivalent, and not measured", start)
    section = text[start:end if end >= 0 else len(text)] if start >= 0 else ""
    names = re.findall(r"`([\w.ǁ]+__mutmut_\d+)`", section)
    return set(names)


def _stratified(module: str, codes: dict, equivalent: set, fresh: dict, plan: dict) -> str:
    """Estimated score when the slowest mutants of a module were run by a random sample
    (mutants/sample-plan.json): the sample's kill rate stands for the untested rest."""
    path = module.replace(".", "/")
    untested = plan.get("untested_before", {}).get(path)
    sample = set(plan.get("names", ())) & set(codes)
    if not untested or not sample:
        return ""

    def tally(keys):
        k = t = 0
        for key in keys:
            code = codes[key]
            if code is None or key in equivalent:
                continue
            t += 1
            k += code in KILLED or (code in SURVIVED and fresh.get(key, 0) != 0)
        return k, t

    ka, ta = tally(key for key in codes if key not in sample)
    kb, tb = tally(sample)
    if not tb:
        return ""
    est = (ka + kb / tb * untested) / (ta + untested)
    return f"  est. {100 * est:.1f}% (sample {kb}/{tb} of {untested} slow mutants)"


def main() -> int:
    equivalent = equivalents()
    plan_file = ROOT / "mutants" / "sample-plan.json"
    plan = json.loads(plan_file.read_text()) if plan_file.exists() else {}
    fresh_file = ROOT / "mutants" / "fresh-results.json"
    fresh = json.loads(fresh_file.read_text()) if fresh_file.exists() else {}
    rows = []
    for meta in sorted((ROOT / "mutants").glob("**/*.py.meta")):
        module = str(meta.relative_to(ROOT / "mutants"))[:-len(".py.meta")].replace("/", ".")
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        c = Counter()
        for key, code in codes.items():
            if code is None:
                c["untested"] += 1
            elif code in KILLED:
                c["killed"] += 1
            elif code in SURVIVED and fresh.get(key, 0) != 0:
                c["killed"] += 1                      # killed when run in a fresh process
                c["fresh"] += 1
            elif key in equivalent:
                c["equivalent"] += 1
            elif code in SURVIVED:
                c["survived"] += 1
            elif code in NO_TESTS:
                c["no tests"] += 1
            else:
                c["other"] += 1
        rows.append((module, c, _stratified(module, codes, equivalent, fresh, plan)))
    if not rows:
        print("no results: run scripts/mutation first", file=sys.stderr)
        return 1
    print(f"{'module':28} {'killed':>7} {'survived':>8} {'no tests':>8} {'equiv.':>6} "
          f"{'untested':>8} {'fresh':>5} {'score':>7}")
    total = Counter()
    for module, c, note in rows:
        total.update(c)
        print(_row(module, c) + note)
    print(_row("all", total))
    return 0


def _row(name: str, c: Counter) -> str:
    denominator = c["killed"] + c["survived"] + c["no tests"] + c["other"]
    score = f"{100 * c['killed'] / denominator:6.1f}%" if denominator else "     -"
    return (f"{name:28} {c['killed']:7} {c['survived'] + c['other']:8} {c['no tests']:8} "
            f"{c['equivalent']:6} {c['untested']:8} {c['fresh']:5} {score:>7}")


if __name__ == "__main__":
    sys.exit(main())
