#!/usr/bin/env python3
"""Regenerates every solver spec into a temporary folder (twice) and compares the output byte
for byte with the copy the build uses. Fails on any difference, on a missing banner, or when
the generated text carries something that varies between machines (an absolute path)."""

import argparse
import filecmp
import os
import subprocess
import sys
import tempfile


def generate(python, generator, spec, repo_root, out_dir):
    subprocess.run([python, generator, "--spec", spec, "--repo-root", repo_root, "--out-dir", out_dir],
                   check=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--generator", required=True)
    parser.add_argument("--repo-root", required=True)
    parser.add_argument("--build-dir", required=True, help="folder holding the build's <stem>_qp.*")
    parser.add_argument("specs", nargs="+")
    args = parser.parse_args()
    failures = []
    checked = 0
    with tempfile.TemporaryDirectory() as first, tempfile.TemporaryDirectory() as second:
        for spec in args.specs:
            generate(sys.executable, args.generator, spec, args.repo_root, first)
            generate(sys.executable, args.generator, spec, args.repo_root, second)
        for name in sorted(os.listdir(first)):
            a = os.path.join(first, name)
            b = os.path.join(second, name)
            built = os.path.join(args.build_dir, name)
            checked += 1
            if not filecmp.cmp(a, b, shallow=False):
                failures.append("%s differs between two runs of the generator" % name)
            if not os.path.exists(built):
                failures.append("%s is missing from the build (%s)" % (name, args.build_dir))
            elif not filecmp.cmp(a, built, shallow=False):
                failures.append("%s differs from the build's copy %s" % (name, built))
            with open(a, "r", encoding="utf-8") as f:
                text = f.read()
            rel_spec_seen = text.startswith("// generated from ") and "do not edit" in text.splitlines()[0]
            if not rel_spec_seen:
                failures.append("%s does not start with the 'generated from ..., do not edit' banner" % name)
            if os.path.abspath(args.repo_root) in text:
                failures.append("%s contains an absolute path" % name)
    for f in failures:
        print("FAIL: " + f)
    print("%d generated files checked, %d problems" % (checked, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
