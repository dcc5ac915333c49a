#!/usr/bin/env bash
# check-memory: valgrind memcheck of the tests that cross into C (issue 7).
#
#   scripts/check-memory.sh [--quick]      (make check-memory)
#
# Runs under memcheck, one after the other:
#   - the -sys crates' own tests (create and free an Ipopt problem and an
#     NLopt optimizer);
#   - the program crate's Ipopt and NLopt conformance suites
#     (crates/program/tests/ipopt.rs, nlopt.rs), its failure tests
#     (failures.rs: panics caught inside C callbacks, NaN, bad options),
#     the fault matrix (reliability_faults.rs) and the 8-thread test
#     (threads.rs: Ipopt's process-wide lock, NLopt and the interior-point
#     backend at once);
#   - trajectory solves through the library on both backends
#     (tests/reliability_solve.rs: an iteration limit and an infeasible
#     scene), and a whole solve from the command line,
#     `mott solve freebody --backend ipopt --knots 12`.
# --quick skips the two slowest (reliability_faults, threads).
#
# A job passes when memcheck reports no error (no invalid read or write,
# no use of uninitialised values, no bad free) and no block "definitely
# lost", and the program itself succeeds. Suppressions, each with the
# reason, are in scripts/valgrind.supp. Logs: $TARGET/check-memory/*.log.
# Measured: 15 minutes of memcheck runs on 2 cores with a load average of
# about 5 from other builds (the fault matrix 7 of them; --quick skips it
# and the threads), after the build.
set -euo pipefail

cd "$(dirname "$0")/.."
CARGO=${CARGO:-cargo}
QUICK=0
[ "${1:-}" = "--quick" ] && QUICK=1

if ! command -v valgrind >/dev/null; then
    echo "check-memory: valgrind is not installed (Debian: apt-get install valgrind)" >&2
    exit 2
fi

TARGET=${CARGO_TARGET_DIR:-target}
LOGS="$TARGET/check-memory"
mkdir -p "$LOGS"
SUPP="$PWD/scripts/valgrind.supp"

echo "check-memory: building the test binaries (test profile, with debug info)"
# One build; the executables are read from cargo's JSON messages.
EXES=$("$CARGO" test --no-run --lib \
    -p ipopt-sys -p nlopt-sys \
    -p mott-program --test ipopt --test nlopt --test failures --test reliability_faults --test threads \
    -p mott --test reliability_solve \
    --message-format=json 2>"$LOGS/build.log" | python3 -c '
import json, sys
for line in sys.stdin:
    try:
        m = json.loads(line)
    except ValueError:
        continue
    if m.get("reason") != "compiler-artifact" or not m.get("executable"):
        continue
    t = m["target"]
    if m["profile"]["test"]:
        print(t["name"] + "=" + m["executable"])
    elif t["kind"] == ["bin"] and t["name"] == "mott":
        print("mott-bin=" + m["executable"])
') || { echo "check-memory: the build failed, see $LOGS/build.log" >&2; tail -20 "$LOGS/build.log" >&2; exit 1; }

exe() {
    local name=$1 line
    line=$(printf '%s\n' "$EXES" | grep "^$name=" | head -1) || true
    if [ -z "$line" ]; then
        echo "check-memory: no executable for $name" >&2
        exit 1
    fi
    printf '%s' "${line#*=}"
}

VALGRIND=(valgrind --tool=memcheck --leak-check=full
    --show-leak-kinds=definite --errors-for-leak-kinds=definite
    --error-exitcode=99 --num-callers=40 --suppressions="$SUPP")

failed=0
# run LABEL COMMAND...: one job under memcheck.
run() {
    local label=$1
    shift
    local log="$LOGS/$label.log" out="$LOGS/$label.out" start end status errors lost
    start=$(date +%s)
    set +e
    "${VALGRIND[@]}" --log-file="$log" "$@" >"$out" 2>&1
    status=$?
    set -e
    end=$(date +%s)
    errors=$(grep -h "ERROR SUMMARY" "$log" | awk '{s += $4} END {print s + 0}')
    lost=$(grep -h "definitely lost:" "$log" | awk '{gsub(",", "", $4); s += $4} END {print s + 0}')
    if [ "$status" -eq 0 ] && [ "$errors" -eq 0 ]; then
        printf '  ok    %-26s %4ss  0 errors, %s bytes definitely lost\n' "$label" $((end - start)) "$lost"
    else
        failed=1
        printf '  FAIL  %-26s %4ss  exit %s, %s errors, %s bytes definitely lost (see %s)\n' \
            "$label" $((end - start)) "$status" "$errors" "$lost" "$log"
        grep -h -A12 -E "Invalid (read|write)|uninitialised|definitely lost in|Mismatched free|Invalid free" "$log" | head -60 || true
        tail -5 "$out" || true
    fi
}

# Resolve every executable first: a missing one stops the check.
IPOPT_SYS=$(exe ipopt_sys)
NLOPT_SYS=$(exe nlopt_sys)
IPOPT=$(exe ipopt)
NLOPT=$(exe nlopt)
FAILURES=$(exe failures)
FAULTS=$(exe reliability_faults)
THREADS=$(exe threads)
SOLVE=$(exe reliability_solve)
MOTT=$(exe mott-bin)

echo "check-memory: valgrind memcheck (logs in $LOGS)"
run ipopt-sys "$IPOPT_SYS" --test-threads=1
run nlopt-sys "$NLOPT_SYS" --test-threads=1
run ipopt-conformance "$IPOPT" --test-threads=1
run nlopt-conformance "$NLOPT" --test-threads=1
run program-failures "$FAILURES" --test-threads=1
if [ "$QUICK" -eq 0 ]; then
    run program-faults "$FAULTS" --test-threads=1
    run program-threads "$THREADS"
fi
run trajectory-library "$SOLVE" --test-threads=1 \
    iteration_limits_come_back infeasible_scenes_come_back
run trajectory-cli "$MOTT" solve freebody --backend ipopt --knots 12 --quiet

if [ "$failed" -ne 0 ]; then
    echo "check-memory: FAILED" >&2
    exit 1
fi
echo "check-memory: clean"
