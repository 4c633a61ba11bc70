# What the command-line tests share: `source "$(dirname "$0")/lib.sh"` after setting `bin`.
# A scratch directory $tmp (removed at exit), pass and fail counters, and the check of bad
# input: exit status 2 and one line on stderr that names the culprit.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
fail=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
check() { if eval "$2"; then ok; else bad "$1"; fi; }  # check "what" "shell condition"

# expect_error "what" "substring" -- ARGS...: `$bin ARGS` must exit 2 with one line on stderr
# that holds the substring. A script may define before_error (run first) and after_error
# (prints why and returns non-zero if the command left something behind).
expect_error() {
  local what="$1" needle="$2"
  shift 3
  if declare -F before_error >/dev/null; then before_error; fi
  "$bin" "$@" >"$tmp/stdout" 2>"$tmp/stderr" </dev/null
  local rc=$?
  if [ "$rc" -ne 2 ]; then bad "$what: exit $rc, expected 2"; cat "$tmp/stderr" "$tmp/stdout"; return; fi
  if [ "$(wc -l <"$tmp/stderr")" -ne 1 ]; then bad "$what: not one line on stderr"; cat "$tmp/stderr"; return; fi
  if ! grep -qF -- "$needle" "$tmp/stderr"; then bad "$what: stderr lacks '$needle'"; cat "$tmp/stderr"; return; fi
  if declare -F after_error >/dev/null; then
    local why
    if ! why=$(after_error); then bad "$what: $why"; return; fi
  fi
  ok
}

# wait_until SECONDS "shell condition": polls every 0.1 s; false if the time ran out.
wait_until() {
  local i
  for i in $(seq $(($1 * 10))); do
    if eval "$2"; then return 0; fi
    sleep 0.1
  done
  return 1
}

# interrupt PID: SIGINT until the process ends (a script's background job ignores SIGINT
# until the command installs its handler), at most 60 s, then kill -9 and a failure; returns
# the process's exit status.
interrupt() {
  local i
  for i in $(seq 300); do
    kill -INT "$1" 2>/dev/null || break
    sleep 0.2
  done
  if kill -9 "$1" 2>/dev/null; then bad "process $1 did not stop on SIGINT"; fi
  wait "$1"
}

# The summary line, and the script's status.
finish() {
  echo "$passed passed, $fail failed"
  [ "$fail" -eq 0 ]
  exit
}
