#!/usr/bin/env python3
"""The examples test (examples_test.py) on constructed repositories: a page whose ```sh blocks hold
no runnable example fails, naming the page, whether it has no tra line at all or only lines marked
not run; a page with one passes. The tra it runs is a stand-in script that exits 0, so the result
depends on the pages alone.

usage: examples_self_test.py
"""
import io
import os
import sys
import tempfile
from contextlib import redirect_stdout

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import examples_test  # noqa: E402

RUNNABLE = "# Page\n\n```sh\nbuild/src/tra simulate studies/case1.ini --out out/case1\n```\n"
NO_TRA_LINE = "# Page\n\n```sh\ncmake --build build -j2\n```\n"
ONLY_NOT_RUN = ("# Page\n\n<!-- examples: not run (needs a cluster) -->\n```sh\n"
                "build/src/tra montecarlo --out out/mc\n```\n")
NO_SH_BLOCK = "# Page\n\nNo commands here.\n"


def run(pages):
    """(exit code, output) of examples_test.main on a repository holding `pages` (name -> text)."""
    with tempfile.TemporaryDirectory(prefix="tra-examples-self-") as root:
        os.makedirs(os.path.join(root, "docs"))
        os.makedirs(os.path.join(root, "studies"))
        for name, text in pages.items():
            with open(os.path.join(root, name), "w", encoding="utf-8") as f:
                f.write(text)
        tra = os.path.join(root, "fake-tra")
        with open(tra, "w", encoding="utf-8") as f:
            f.write("#!/bin/sh\nexit 0\n")
        os.chmod(tra, 0o755)
        sys.argv = ["examples_test.py", root, tra]
        out = io.StringIO()
        with redirect_stdout(out):
            code = examples_test.main()
        return code, out.getvalue()


def main():
    failures = []

    def expect(what, cond, output):
        if not cond:
            failures.append(what + "\n" + output)

    code, out = run({"README.md": RUNNABLE, "docs/plain.md": NO_SH_BLOCK})
    expect("a runnable example and a page without ```sh blocks pass", code == 0 and "1 examples run, 0 failed" in out,
           out)
    for label, page in (("no tra line", NO_TRA_LINE), ("only examples marked not run", ONLY_NOT_RUN)):
        code, out = run({"README.md": RUNNABLE, "docs/empty.md": page})
        expect(f"a page with {label} fails", code == 1, out)
        expect(f"the failure of a page with {label} names it",
               "FAILED docs/empty.md: its ```sh blocks hold no runnable example" in out, out)
    for f in failures:
        print("FAILED " + f)
    print(f"{len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
