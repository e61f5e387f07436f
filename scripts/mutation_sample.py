"""Pick a seeded random sample of a module's untested mutants and record it as the
sample plan that scripts/mutation_summary.py extrapolates from (mutants/sample-plan.json).

Usage: python scripts/mutation_sample.py MODULE N      (e.g. tacan_core.waves 80)

Prints the chosen mutant names, one a line, for ``mutmut run <names>``:

    scripts/mutation $(.venv/bin/python scripts/mutation_sample.py tacan_core.waves 80)

The sample is random.Random(13) over the sorted names of the module's mutants that have
no result yet, so the same command picks the same mutants on the same code. For a module
with far more mutants than time, the sample's kill rate is the estimate for the rest
(the summary's "est." column says so, with the sample's size).
"""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "mutants" / "sample-plan.json"


def main() -> int:
    module, n = sys.argv[1], int(sys.argv[2])
    path = module.replace(".", "/")
    codes = json.loads((ROOT / "mutants" / f"{path}.py.meta").read_text())["exit_code_by_key"]
    untested = sorted(k for k, v in codes.items() if v is None)
    plan = json.loads(PLAN.read_text()) if PLAN.exists() else {}
    before = plan.setdefault("untested_before", {})
    names = set(plan.get("names", ()))
    if path in before:          # already sampled: the same names again
        chosen = sorted(k for k in names if k.startswith(module + "."))
    else:
        chosen = sorted(random.Random(13).sample(untested, min(n, len(untested))))
        before[path] = len(untested)
        plan["names"] = sorted(names | set(chosen))
        PLAN.write_text(json.dumps(plan, indent=0, sort_keys=True))
    print("\n".join(chosen))
    return 0


if __name__ == "__main__":
    sys.exit(main())
