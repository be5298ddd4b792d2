#!/usr/bin/env python3
"""Runs every command line of the README and of docs/*.md as written, on small budgets.

usage: examples_test.py REPOSITORY_ROOT TRA [--python MODULE_DIR] [--list]

Every line of a ```sh block that starts with `build/src/tra`, `tra` or `mpirun ... build/src/tra`
(a trailing backslash joins the next line; a `#` comment is dropped) is an example. They run in the
order of the page, each page in a fresh folder that holds the repository's studies/ (linked) and a
copy of the inputs its examples read from reports/ (the study files, the committed Monte Carlo
study's runs), so an example that writes into reports/ writes into the copy. The budget options
below replace the example's own value of the option or are added to it, so that every example runs
in seconds; nothing else is changed. A block after the line `<!-- examples: not run (REASON) -->`
is listed with its reason and not run. An example passes when it exits 0; the test fails naming
the page, the line, the command and its output. A page with a ```sh block but no example that runs
(none, or every one marked not run) fails too: nothing on it would be checked.

Every ```python block is an example too, run whole as a script (after the page's command lines) by
this python in the page's folder
with the Python module `tra` importable from MODULE_DIR (--python; without it the blocks are listed
as not run). Its budget is its own: keep it to seconds.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

# The options that bound each command's work, and the values the examples run with.
BUDGETS = {
    "simulate": {},
    "reproduce": {},
    "linearize": {},
    "optimize": {"--optimize.max_evals": "24", "--optimize.starts": "2", "--optimize.uncertain_samples": "4",
                 "--optimize.polish_max_evals": "12"},
    "pareto": {"--pareto.points": "3", "--pareto.max_evals": "16"},
    "montecarlo": {"--mc.runs": "20"},
    "worstcase": {"--worstcase.global_evals": "40", "--worstcase.local_evals": "12", "--worstcase.polishes": "1",
                  "--worstcase.design_points": "8", "--worstcase.check_points": "8", "--worstcase.samples": "16"},
    "fit": {"--fit.max_evals": "40", "--fit.starts": "2"},
}
POSITIONAL_BUDGETS = {"--coverage": "20"}  # fit --coverage N (its least)
NOT_RUN = re.compile(r"^<!-- examples: not run \((.+)\) -->$")


def examples(page):
    """(line, command, reason or None) of every example of a page."""
    out, lines = [], open(page, encoding="utf-8").read().split("\n")
    i, reason, fenced, language = 0, None, False, ""
    while i < len(lines):
        stripped = lines[i].strip()
        m = NOT_RUN.match(stripped)
        if m and not fenced:
            reason = m.group(1)
        elif stripped.startswith("```"):
            if not fenced:
                fenced, language = True, stripped[3:].strip()
            else:
                fenced, reason = False, None
        elif fenced and language == "sh":
            start, text = i + 1, stripped
            while text.endswith("\\") and i + 1 < len(lines):
                i += 1
                text = text[:-1] + " " + lines[i].strip()
            text = re.sub(r"\s+#.*$", "", text)
            if re.match(r"^(mpirun .*)?(build/src/)?tra ", text):
                out.append((start, text, reason))
        i += 1
    return out


def python_examples(page):
    """(line, code, reason or None) of every ```python block of a page."""
    out, lines = [], open(page, encoding="utf-8").read().split("\n")
    i, reason = 0, None
    while i < len(lines):
        stripped = lines[i].strip()
        m = NOT_RUN.match(stripped)
        if m:
            reason = m.group(1)
        elif stripped.startswith("```"):
            start, body = i + 1, []
            i += 1
            while i < len(lines) and not lines[i].strip().startswith("```"):
                body.append(lines[i])
                i += 1
            if stripped[3:].strip() == "python":
                out.append((start + 1, "\n".join(body) + "\n", reason))
            reason = None
        i += 1
    return out


def run_python(name, line, code, folder, module_dir, failures):
    script = os.path.join(folder, f"example_{line}.py")
    with open(script, "w", encoding="utf-8") as f:
        f.write(code)
    env = dict(os.environ, PYTHONPATH=module_dir, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, script], cwd=folder, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, timeout=600)
    if run.returncode != 0:
        failures.append(f"{name}:{line}: the python block\n  exit {run.returncode}\n"
                        + "\n".join("  | " + l for l in run.stdout.splitlines()[-15:]))


def with_budget(words):
    """The words of a command line with the budget options of its command."""
    idx = next(i for i, w in enumerate(words) if w in ("tra", "build/src/tra"))
    command = words[idx + 1] if idx + 1 < len(words) else ""
    if "--help" in words:
        return words
    budget = dict(BUDGETS.get(command, {}))
    if "--mc.sensitivity=sobol" in words:
        budget["--mc.runs"] = "40"  # whole base rows of the Saltelli design (8 inputs + 2)
    out, seen = [], set()
    for i, w in enumerate(words):
        key = w.split("=", 1)[0]
        if key in budget and "=" in w:
            out.append(key + "=" + budget[key])
            seen.add(key)
        elif i > 0 and words[i - 1] in POSITIONAL_BUDGETS:
            out.append(POSITIONAL_BUDGETS[words[i - 1]])
        else:
            out.append(w)
    if command in ("simulate", "linearize", "reproduce") or "--evaluate" in words or "--replay" in words \
            or "--resume" in words or "--report" in words or "--merge" in words:
        return out
    if any(w.startswith("--optimize.algorithm=G") for w in words):
        seen.add("--optimize.starts")  # a global algorithm runs once
    return out + [k + "=" + v for k, v in budget.items() if k not in seen]


def prepare(root, folder):
    os.symlink(os.path.join(root, "studies"), os.path.join(folder, "studies"))
    for dirpath, _, files in os.walk(os.path.join(root, "reports")):
        rel = os.path.relpath(dirpath, root)
        for f in files:
            keep = f.endswith(".ini") or (rel == os.path.join("reports", "robustness")
                                          and f in ("runs.csv", "summary.json", "envelope.csv"))
            if keep:
                os.makedirs(os.path.join(folder, rel), exist_ok=True)
                shutil.copy(os.path.join(dirpath, f), os.path.join(folder, rel, f))


SH_FENCE = re.compile(r"^```sh\s*$")


def has_sh_block(page):
    return any(SH_FENCE.match(line.strip()) for line in open(page, encoding="utf-8"))


def main():
    root, tra = sys.argv[1], sys.argv[2]
    module_dir = sys.argv[sys.argv.index("--python") + 1] if "--python" in sys.argv else None
    pages = [os.path.join(root, "README.md")] + sorted(
        os.path.join(root, "docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    failures, ran, skipped = [], 0, []
    for page in pages:
        name = os.path.relpath(page, root)
        found = examples(page)
        blocks = python_examples(page)
        if "--list" in sys.argv:
            for line, text, reason in found:
                print(f"{name}:{line}: {text}" + (f"  [not run: {reason}]" if reason else ""))
            for line, _, reason in blocks:
                print(f"{name}:{line}: ```python block" + (f"  [not run: {reason}]" if reason else ""))
            continue
        if has_sh_block(page) and not any(reason is None for _, _, reason in found):
            failures.append(f"{name}: its ```sh blocks hold no runnable example (a line starting with build/src/tra, "
                            "tra or mpirun ... build/src/tra that is not marked not run): nothing on the page is "
                            "checked")
        with tempfile.TemporaryDirectory(prefix="tra-examples-") as folder:
            prepare(root, folder)
            os.makedirs(os.path.join(folder, "build", "src"))
            os.symlink(tra, os.path.join(folder, "build", "src", "tra"))
            for line, text, reason in found:
                if reason:
                    skipped.append(f"{name}:{line}: {text} (not run: {reason})")
                    continue
                words = shlex.split(text)
                if words[0] == "mpirun" and shutil.which("mpirun") is None:
                    skipped.append(f"{name}:{line}: {text} (no mpirun on this machine)")
                    continue
                words = [tra if w in ("tra", "build/src/tra") else w for w in with_budget(words)]
                run = subprocess.run(words, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, timeout=600)
                ran += 1
                if run.returncode != 0:
                    failures.append(f"{name}:{line}: {text}\n  ran: {' '.join(words)}\n  exit {run.returncode}\n"
                                    + "\n".join("  | " + l for l in run.stdout.splitlines()[-15:]))
            for line, code, reason in blocks:
                if reason or module_dir is None:
                    skipped.append(f"{name}:{line}: ```python block (not run: "
                                   f"{reason or 'the Python module is not built'})")
                    continue
                run_python(name, line, code, folder, module_dir, failures)
                ran += 1
    if "--list" in sys.argv:
        return 0
    for s in skipped:
        print("skipped " + s)
    print(f"{ran} examples run, {len(failures)} failed, {len(skipped)} not run")
    for f in failures:
        print("FAILED " + f)
    return 1 if failures or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
