#!/usr/bin/env python3
"""Summarise the gtest / rostest JUnit results of a build into one line.

  test_summary.py RESULTS_DIR [--ctest-rc RC] [--ctest-failed-log FILE]

Reads every *.xml below RESULTS_DIR (catkin writes them to <build>/test_results/<package>/):
each <testcase> counts once; one with a <failure> or <error> child failed; one with a <skipped>
child, status="notrun" or result="skipped"/"suppressed" was skipped; any other passed.
rostest writes the cases of its test nodes to rosunit-*.xml and one wrapper case per test node
to rostest-*.xml; a wrapper case counts only when it failed (the node died, timed out or left
no results), since the node's own cases already count.
A result file that cannot be parsed counts as one failed test, and so does catkin's
MISSING-*.xml (written when a registered test left no result, e.g. because it crashed).

With --ctest-rc, a non-zero ctest exit status that the XML files do not explain (a test
process that crashed or exited non-zero after writing passing results) adds one failure per
test named in --ctest-failed-log (ctest's Testing/Temporary/LastTestsFailed.log), or one
failure if that log is absent.

Prints the failed tests, then, as the last line, "N passed, M failed" (", K skipped" when K > 0).
Exit status: 0 only if no test failed and at least one test passed.
"""
import argparse
import os
import re
import sys
import xml.etree.ElementTree as ET


def classify(case):
    tags = {child.tag for child in case}
    if "failure" in tags or "error" in tags:
        return "failed"
    if ("skipped" in tags or case.get("status") == "notrun"
            or case.get("result") in ("skipped", "suppressed")):
        return "skipped"
    return "passed"


def result_files(results_dir):
    files = []
    for root, _dirs, names in os.walk(results_dir):
        files.extend(os.path.join(root, n) for n in names if n.endswith(".xml"))
    return sorted(files)


def ctest_key(path):
    """The ctest name catkin gives the test behind a result file:
    <pkg>/gtest-<name>.xml -> _ctest_<pkg>_gtest_<name>."""
    pkg = os.path.basename(os.path.dirname(path))
    stem = os.path.basename(path)[:-len(".xml")]
    if stem.startswith("MISSING-"):
        stem = stem[len("MISSING-"):]
    return "_ctest_%s_%s" % (pkg, stem.replace("-", "_", 1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results_dir")
    ap.add_argument("--ctest-rc", type=int, default=None)
    ap.add_argument("--ctest-failed-log", default=None)
    args = ap.parse_args(argv)

    counts = {"passed": 0, "failed": 0, "skipped": 0}
    failed_names = []
    failed_by_key = {}   # ctest key -> number of failed cases in that result file
    rosunit_failed = {}  # package folder -> failed cases in its rosunit-*.xml

    for path in result_files(args.results_dir) if os.path.isdir(args.results_dir) else []:
        rel = os.path.relpath(path, args.results_dir)
        key = ctest_key(path)
        failed_by_key.setdefault(key, 0)
        try:
            root = ET.parse(path).getroot()
        except (ET.ParseError, OSError) as e:
            counts["failed"] += 1
            failed_by_key[key] += 1
            failed_names.append("%s: unreadable result file (%s)" % (rel, e))
            continue
        if os.path.basename(path).startswith("MISSING-"):
            counts["failed"] += 1
            failed_by_key[key] += 1
            failed_names.append("%s: the test left no result (crashed, timed out or never ran)" % rel)
            continue
        base = os.path.basename(path)
        pkg = os.path.basename(os.path.dirname(path))
        for case in root.iter("testcase"):
            status = classify(case)
            if base.startswith("rostest-") and status != "failed":
                continue
            counts[status] += 1
            if status == "failed":
                failed_by_key[key] += 1
                if base.startswith("rosunit-"):
                    rosunit_failed[pkg] = rosunit_failed.get(pkg, 0) + 1
                name = case.get("name", "?")
                cls = case.get("classname")
                failed_names.append("%s: %s" % (rel, "%s.%s" % (cls, name) if cls else name))

    if args.ctest_rc:
        failed_tests = []
        if args.ctest_failed_log and os.path.isfile(args.ctest_failed_log):
            with open(args.ctest_failed_log) as f:
                for line in f:
                    line = line.strip()
                    if line:
                        failed_tests.append(line.split(":", 1)[-1])
        if failed_tests:
            for t in failed_tests:
                k = re.sub(r"\.(test|launch|xml)$", "", t)
                # a rostest's node cases are in rosunit-*.xml files of its package folder
                explained = failed_by_key.get(k) or any(
                    n and k.startswith("_ctest_%s_rostest_" % pkg) for pkg, n in rosunit_failed.items())
                if not explained:
                    counts["failed"] += 1
                    failed_names.append("%s: ctest reports a failure that its results do not show "
                                        "(non-zero exit or crash after writing them)" % t)
        elif not counts["failed"]:
            counts["failed"] += 1
            failed_names.append("ctest exited with status %d" % args.ctest_rc)

    for n in failed_names:
        print("FAILED: " + n)
    total = counts["passed"] + counts["failed"]
    if total == 0:
        print("no test results found under %s: no tests ran" % args.results_dir)
    line = "%d passed, %d failed" % (counts["passed"], counts["failed"])
    if counts["skipped"]:
        line += ", %d skipped" % counts["skipped"]
    print(line)
    sys.stdout.flush()
    return 0 if counts["failed"] == 0 and counts["passed"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
