#!/usr/bin/env python3
"""Compares two folders written by tests/golden/command_set.sh byte for byte, apart from timings
(JSON keys that hold seconds or rates, "... s" and ".../s" in text) and the folders' own paths.
Prints every difference and exits 1 if there is any.

    python3 tests/golden/compare.py /tmp/golden-a /tmp/golden-b
"""
import json, os, re, sys

TIMING_KEYS = {"evaluation_time_s", "fit_wall_s", "runs_per_s", "session_simulation_cpu_s_rank0",
               "session_simulation_s", "session_wall_s", "simulations_per_s", "validation_wall_time_s",
               "wall_s", "wall_time_s", "evaluations_per_second", "simulations_per_second"}
TEXT_RULES = [(re.compile(r"\d[\d.]*(e[-+]?\d+)? ?(s|ms)\b"), "T s"),
              (re.compile(r"\d[\d.]* (runs|samples|simulations|evaluations)/s"), r"T \1/s"),
              (re.compile(r"\d[\d.]* (s|ms) (wall|CPU)"), r"T")]


def scrub(value):
    if isinstance(value, dict):
        return {k: ("T" if k in TIMING_KEYS else scrub(v)) for k, v in value.items()}
    if isinstance(value, list):
        return [scrub(v) for v in value]
    return value


def normal(path, root):
    data = open(path, "rb").read()
    try:
        text = data.decode()
    except UnicodeDecodeError:
        return data
    text = text.replace(root, "DIR")
    if path.endswith(".json"):
        try:
            return json.dumps(scrub(json.loads(text)), indent=1, sort_keys=True)
        except ValueError:
            pass
    for rule, to in TEXT_RULES:
        text = rule.sub(to, text)
    return text


def files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)


def main():
    a, b = sys.argv[1], sys.argv[2]
    fa, fb = files(a), files(b)
    bad = 0
    for f in sorted(set(fa) ^ set(fb)):
        print("only in", a if f in fa else b, ":", f)
        bad += 1
    for f in sorted(set(fa) & set(fb)):
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if open(pa, "rb").read() == open(pb, "rb").read():
            continue
        na, nb = normal(pa, os.path.abspath(a)), normal(pb, os.path.abspath(b))
        if na != nb:
            bad += 1
            print("differs:", f)
            if isinstance(na, str):
                la, lb = na.splitlines(), nb.splitlines()
                shown = 0
                for i in range(max(len(la), len(lb))):
                    x = la[i] if i < len(la) else "<none>"
                    y = lb[i] if i < len(lb) else "<none>"
                    if x != y and shown < 4:
                        print("  line", i + 1, "\n   <", x[:200], "\n   >", y[:200])
                        shown += 1
    print(f"{len(fa)} files compared, {bad} differ")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
