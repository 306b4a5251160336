#!/usr/bin/env python3
"""List C++ functions longer than a limit, longest first.

Usage: tools/function_lengths.py [--over N] [--summary] [PATH...]
       (defaults: --over 60, PATH = components sim tools; a PATH is a folder or a file)

A function's length is the number of lines from the line with its name
through its closing brace, both included, as universal-ctags reports them
(`--fields=+ne`: start and end line of every function definition, members
defined in class bodies included). Lambdas count towards the function
that contains them and are not listed on their own. Exit status 1 when any function is over the limit, so
`--over 120` can serve as a check.
"""
import argparse
import json
import pathlib
import subprocess
import sys

SOURCE_SUFFIXES = {".cpp", ".cc", ".hpp", ".h"}


def function_lengths(dirs):
    paths = [pathlib.Path(d) for d in dirs]
    candidates = [q for p in paths for q in ([p] if p.is_file() else p.rglob("*"))]
    files = sorted(str(p) for p in candidates if p.suffix in SOURCE_SUFFIXES and p.is_file())
    if not files:
        return []
    out = subprocess.run(
        ["ctags", "--output-format=json", "--languages=C++",
         "--language-force=C++", "--kinds-C++=f", "--fields=+neK", "-f", "-",
         *files],
        check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or tag.get("scopeKind") == "function":
            continue
        if "end" not in tag:
            sys.exit(f"ctags found no end for {tag['name']} at {tag['path']}:{tag['line']}")
        name = tag["name"]
        if "scope" in tag:
            name = tag["scope"] + "::" + name
        found.append((tag["end"] - tag["line"] + 1, tag["path"], tag["line"], name))
    return sorted(found, key=lambda f: (-f[0], f[1], f[2]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--over", type=int, default=60, help="report functions longer than this")
    parser.add_argument("--summary", action="store_true", help="print only the counts")
    parser.add_argument("dirs", metavar="PATH", nargs="*", default=["components", "sim", "tools"])
    args = parser.parse_args()

    found = function_lengths(args.dirs)
    long = [f for f in found if f[0] > args.over]
    if not args.summary:
        for length, path, line, name in long:
            print(f"{length:5d}  {path}:{line}  {name}")
    over_120 = sum(1 for f in found if f[0] > 120)
    over_60 = sum(1 for f in found if f[0] > 60)
    print(f"{len(found)} functions; {over_60} over 60 lines, {over_120} over 120 lines")
    return 1 if long else 0


if __name__ == "__main__":
    sys.exit(main())
