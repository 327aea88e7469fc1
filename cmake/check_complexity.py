#!/usr/bin/env python3
"""Every function of the given folders reads at once: clang-tidy's cognitive
complexity (readability-function-cognitive-complexity) at most THRESHOLD, except the
functions the exceptions file names, each at most its recorded value. The file may
only shrink: an entry a function has outgrown, or one no longer needed (the function
is within the threshold, or gone), fails the check, so an entry is lowered or removed
in the commit that simplifies its function, and none is ever added to let a new
function through.

  check_complexity.py --source-dir DIR --exceptions FILE [--database compile_commands.json]
                      [--clang-tidy PROGRAM] [--threshold 25] [--jobs 2] FOLDER...

With --database (a build's compile_commands.json), each .cpp of the folders is checked
with its build's compile command, a unity source parsed once for the files it holds;
one the build does not compile (the MPI executor in a build without MPI) is listed as
not checked. Without it, each file is compiled as -std=c++20 -I DIR.

The exceptions file: one `path function complexity` a line (path from DIR), `#` a comment.
"""
import argparse
import collections
import concurrent.futures
import json
import os
import re
import subprocess
import sys
import tempfile

WARNING = re.compile(r"^(?P<file>[^:\n]+):(?P<line>\d+):\d+: warning: (?:function '(?P<name>[^']+)'|(?P<lambda>lambda)) "
                     r"has cognitive complexity of (?P<n>\d+) \(threshold \d+\)", re.M)


def read_database(path):
    """The build's compile commands, and for each unity source the files it includes.
    Warnings are not this check's: -Werror goes (clang does not know every g++ warning
    option, and an unknown one would then stop the parse)."""
    entries, unity = [], {}
    for e in json.load(open(path)):
        entries.append(dict(e, command=re.sub(r" -Werror(?=\s|$)", "", e["command"])))
        if "/Unity/unity_" in e["file"]:
            with open(e["file"]) as source:
                unity[e["file"]] = [os.path.realpath(f) for f in re.findall(r'#include "([^"]+)"', source.read())]
    return entries, unity


def translation_units(files, entries, unity):
    """What clang-tidy parses to see every file: a unity source once for all the files it
    holds (one parse of the shared headers, not one per file), a file the build compiles
    alone as itself. The files no unit holds are returned apart."""
    wanted, units, covered = set(files), [], set()
    for e in entries:
        held = set(unity.get(e["file"], [os.path.realpath(e["file"])])) & wanted
        if held - covered:
            units.append(e["file"])
            covered |= held
    return units, sorted(wanted - covered)


def read_exceptions(path):
    allowed = collections.defaultdict(list)
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            fields = line.split()
            if len(fields) != 3 or not fields[2].isdigit():
                sys.exit(f"{path}:{number}: expected `path function complexity`, got `{line}`")
            allowed[(fields[0], fields[1])].append(int(fields[2]))
    return allowed


def run_tidy(args, database_dir, file):
    command = [args.clang_tidy, "--quiet", "--checks=-*,readability-function-cognitive-complexity",
               "--config={CheckOptions: [{key: readability-function-cognitive-complexity.Threshold, value: %d}, "
               "{key: readability-function-cognitive-complexity.DescribeBasicIncrements, value: false}]}"
               % args.threshold,
               "--extra-arg=-Wno-unknown-warning-option", f"--header-filter=^{re.escape(args.source_dir)}/", file]
    if database_dir:
        command[1:1] = ["-p", database_dir]
    else:
        command += ["--", "-std=c++20", f"-I{args.source_dir}"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        errors = [l for l in (done.stdout + done.stderr).splitlines() if "error:" in l]
        return file, None, errors or [f"clang-tidy exited with {done.returncode}"]
    return file, done.stdout, []


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--exceptions", required=True)
    parser.add_argument("--database")
    parser.add_argument("--clang-tidy", default="clang-tidy")
    parser.add_argument("--threshold", type=int, default=25)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("folders", nargs="+")
    args = parser.parse_args()
    args.source_dir = os.path.realpath(args.source_dir)

    files = sorted(os.path.join(root, f) for folder in args.folders
                   for root, _, names in os.walk(os.path.join(args.source_dir, folder))
                   for f in names if f.endswith(".cpp"))
    with tempfile.TemporaryDirectory() as scratch:
        database_dir = None
        units = files
        if args.database:
            entries, unity = read_database(args.database)
            units, unbuilt = translation_units(files, entries, unity)
            for f in unbuilt:
                print(f"not checked (this build does not compile it): {os.path.relpath(f, args.source_dir)}")
            files = [f for f in files if f not in unbuilt]
            with open(os.path.join(scratch, "compile_commands.json"), "w") as out:
                json.dump(entries, out)
            database_dir = scratch
        if not files:
            sys.exit("no file to check")
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            results = list(pool.map(lambda f: run_tidy(args, database_dir, f), units))

    problems, found = [], {}
    for file, output, errors in results:
        problems += [f"{os.path.relpath(file, args.source_dir)}: clang-tidy could not read it: {e}" for e in errors]
        for m in WARNING.finditer(output or ""):
            path = os.path.relpath(os.path.realpath(m["file"]), args.source_dir)
            name = m["name"] or "lambda"
            found[(path, int(m["line"]), name)] = int(m["n"])  # a header's function, once

    allowed = read_exceptions(args.exceptions)
    by_key = collections.defaultdict(list)
    for (path, line, name), n in found.items():
        by_key[(path, name)].append((n, line))
    for key in sorted(set(by_key) | set(allowed)):
        path, name = key
        have = sorted(by_key.get(key, []), reverse=True)
        limits = sorted(allowed.get(key, []), reverse=True)
        for i, (n, line) in enumerate(have):
            if i >= len(limits):
                problems.append(f"{path}:{line}: {name} has cognitive complexity {n} (at most {args.threshold}): "
                                "split it")
            elif n > limits[i]:
                problems.append(f"{path}:{line}: {name} has cognitive complexity {n}, more than its exception's "
                                f"{limits[i]}: an exception may only shrink")
            elif n < limits[i]:
                problems.append(f"{path}:{line}: {name} is down to cognitive complexity {n}: lower its exception "
                                f"from {limits[i]} to {n}")
        for limit in limits[len(have):]:
            problems.append(f"{path}: {name} no longer needs its exception ({limit}): remove the entry")

    for p in problems:
        print(p)
    checked = f"{len(files)} files, threshold {args.threshold}, {sum(map(len, allowed.values()))} exceptions"
    if problems:
        sys.exit(f"cognitive complexity: {len(problems)} problems ({checked}; {args.exceptions})")
    print(f"cognitive complexity: every function within its limit ({checked})")


if __name__ == "__main__":
    main()
