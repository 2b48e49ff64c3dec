"""Checks the output of the Fortran example (fortran/column.f90) against the CLI.

    python compare_fortran.py OUTPUT CLI...

For every cell of OUTPUT, the state it printed (volume fractions and temperature, 17 significant
digits, so exactly the doubles it used) is written as an input of `enskog eval` with the mixture of
examples/binary-glass-steel.json; each printed output must match the CLI's JSON within 1e-11
(relative), and a cell that failed must fail in the CLI with the same message. The tolerance is
that of the HCS solver, not round-off: the example warm-starts each cell from the previous step's
ratios while the CLI starts from γ_i = 1, and the two iterations stop at different points inside
the solver's tolerance (scaled residual 1e-12); the outputs then differ by up to ~1e-13. Prints
"N passed, M failed" and exits non-zero if any check failed.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RTOL = 1e-11


def flat(value):
    if isinstance(value, list):
        return [x for v in value for x in flat(v)]
    return [value]


def parse(text):
    """[(cell, status, message, {key: [values]})] from the example's detailed report."""
    cells = []
    for line in text.splitlines():
        m = re.match(r"cell (\d+) status (-?\d+) ?(.*)$", line)
        if m:
            cells.append((int(m[1]), int(m[2]), m[3].strip(), {}))
        elif line.startswith("  ") and cells:
            key, *values = line.split()
            cells[-1][3][key] = [float(v) for v in values]
    return cells


def main():
    output, cli = Path(sys.argv[1]).read_text(), sys.argv[2:]
    base = json.loads((ROOT / "examples" / "binary-glass-steel.json").read_text())
    base.pop("units")
    passed = failed = 0
    cells = parse(output)
    if not cells:
        print("no cells in the output")
        sys.exit(1)
    for cell, status, message, values in cells:
        doc = json.loads(json.dumps(base))
        if status == 0:
            for sp, phi in zip(doc["species"], values.pop("volume_fraction")):
                sp["volume_fraction"] = phi
            doc["temperature"] = values.pop("temperature")[0]
        else:
            for sp in doc["species"]:
                sp["volume_fraction"] = 0.0  # the example's freeboard cell
        p = subprocess.run([*cli, "eval", "-", "--json"], input=json.dumps(doc), capture_output=True, text=True)
        if status != 0:
            cli_message = p.stderr.strip().removeprefix("error: <stdin>: ")
            ok = p.returncode == 2 and message.removeprefix("invalid input: ") == cli_message
            print(f"cell {cell}: status {status}, CLI exit {p.returncode}: {'ok' if ok else 'MISMATCH'} ({message})")
            passed, failed = passed + ok, failed + (not ok)
            continue
        if p.returncode != 0:
            print(f"cell {cell}: CLI failed: {p.stderr.strip()}")
            failed += 1
            continue
        expected = json.loads(p.stdout)
        worst = 0.0
        for key, got in values.items():
            want = flat(expected[key])
            if len(want) != len(got):
                print(f"cell {cell}: {key}: {len(got)} values, CLI {len(want)}")
                failed += 1
                continue
            for g, w in zip(got, want):
                err = 0.0 if g == w else abs(g - w) / max(abs(g), abs(w))
                worst = max(worst, err)
                if err > RTOL:
                    print(f"cell {cell}: {key}: {g!r} vs CLI {w!r} (relative difference {err:.2e})")
                    failed += 1
                else:
                    passed += 1
        print(f"cell {cell}: {sum(len(v) for v in values.values())} values, largest relative difference {worst:.1e}")
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
