#!/usr/bin/env bash
# expect_one_line CODE REGEX CMD...: CMD must exit with CODE and print exactly one line on stderr
# matching REGEX (extended regular expression).
expect_one_line() {
  local code=$1 regex=$2
  shift 2
  local err rc=0
  err=$("$@" 2>&1 >/dev/null) || rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: exit $rc, expected $code: $*"; echo "$err"; exit 1; fi
  if [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then echo "FAIL: expected one line on stderr: $*"; echo "$err"; exit 1; fi
  if ! printf '%s\n' "$err" | grep -Eq -- "$regex"; then echo "FAIL: '$err' does not match '$regex'"; exit 1; fi
  echo "ok ($rc): $err"
}
