#!/bin/sh
# C++-level smoke checks of the synthesizer binary (run by `make -C slugs test`).
# Each tests/cases/*.slugsin names its expected verdict in a first-line comment
# `# expect: realizable` / `# expect: unrealizable` / `# expect: error`; the verdict (or the
# exit status 1 and a located `file:line: error:` message) must match. The thorough golden
# and differential tests are in tests/slugs_golden and tests/slugs (pytest).
bin="$1"
dir="$(dirname "$0")/cases"
fail=0
n=0
for f in "$dir"/*.slugsin; do
  n=$((n + 1))
  want=$(sed -n '1s/^# expect: //p' "$f")
  err=$("$bin" "$f" 2>&1 >/dev/null)
  rc=$?
  case "$want" in
    realizable)   echo "$err" | grep -q '^RESULT: Specification is realizable\.$' && [ $rc -eq 0 ] || { echo "FAIL $f: $err"; fail=1; } ;;
    unrealizable) echo "$err" | grep -q '^RESULT: Specification is unrealizable\.$' && [ $rc -eq 0 ] || { echo "FAIL $f: $err"; fail=1; } ;;
    error)        [ $rc -eq 1 ] && echo "$err" | grep -q ':[0-9][0-9]*: error: ' || { echo "FAIL $f (rc $rc): $err"; fail=1; } ;;
    *)            echo "FAIL $f: no '# expect:' line"; fail=1 ;;
  esac
done
[ $fail -eq 0 ] && echo "slugs: $n C++-level checks passed"
exit $fail
