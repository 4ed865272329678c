#!/bin/sh
# Negative test of tools/check-layering: on the fixture tree (one deliberate violation per
# rule) it must exit 1 and report exactly the violations listed in expected.txt.
#   check_fixture.sh CHECKER FIXTURE_DIR EXPECTED_FILE
checker=$1 fixture=$2 expected=$3
out=$(python3 "$checker" --root "$fixture" 2>/dev/null)
rc=$?
echo "$out"
if [ "$rc" != 1 ]; then
  echo "check_fixture: expected exit 1 from the checker on $fixture, got $rc" >&2
  exit 1
fi
if [ "$out" != "$(cat "$expected")" ]; then
  echo "check_fixture: the report differs from $expected:" >&2
  echo "$out" | diff "$expected" - >&2
  exit 1
fi
echo "check_fixture: $(echo "$out" | wc -l) violations reported, as expected"
