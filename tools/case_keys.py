#!/usr/bin/python3
"""cases/KEYS.md from the programs themselves: every key a case file may hold, as
`orchestrator --keys`, `dem_solver --keys` and `lbm_solver --keys` print it ([output], which all
three read, once).

    case_keys.py BIN_DIR > cases/KEYS.md

The test executables_usage_output_faults checks that cases/KEYS.md is what this prints.
"""
import os
import subprocess
import sys

HEAD = """# Case keys

Every key a case file may hold: its type, its default (required where there is none), its unit in
the case's model units, the values it may take and what it means. A case is one TOML file; each
program reads its sections and refuses an unknown key, a value of the wrong type or one out of
range with the file, line and reason (exit code 2), and `--set SECTION.KEY=VALUE` overrides any
key. Each program prints its own part with `--keys`; this page is what
`tools/case_keys.py build/bin` writes, and a test checks that it still matches the programs.

"""

PARTS = (("orchestrator", "Coupled runs: `orchestrator --keys`", False),
         ("dem_solver", "The rock: `dem_solver --keys`", True),
         ("lbm_solver", "The fluid: `lbm_solver --keys`", True))


def keys(bin_dir, program):
    return subprocess.run([os.path.join(bin_dir, program), "--keys"], check=True,
                          capture_output=True, text=True).stdout


def reference(bin_dir):
    text = HEAD
    for program, title, cut_output in PARTS:
        part = keys(bin_dir, program)
        if cut_output:  # [output] is the same for all three: the orchestrator's part has it
            part = part[:part.index("### `[output]`")]
        text += "## " + title + "\n\n" + part
    return text.rstrip("\n") + "\n"


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: case_keys.py BIN_DIR > cases/KEYS.md")
    sys.stdout.write(reference(sys.argv[1]))
