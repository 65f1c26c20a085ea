#!/bin/sh
# tribodyn-mpi against tribodyn, end to end (ctest label mpi):
# - map and sweep: the CSV files of `mpirun -n 2 tribodyn-mpi` byte for byte
#   those of `tribodyn` (the CSV holds no timing), and the JSON but for the
#   timings and estimates;
# - a rank that fails where rank 0 does not (a bad preset given to rank 1
#   only; a film cache directory rank 1 cannot use): the job exits non-zero
#   with that rank's message and writes nothing;
# - a signal to one rank stops every rank (143), a signal to mpirun ends
#   the job; neither leaves a temporary file or a rank behind;
# - tribodyn itself does not link MPI.
# Needs TD_BINARY, TD_MPI_BINARY and MPIEXEC (the build passes them).
set -u
fail() { echo "FAIL: $*" >&2; exit 1; }
: "${TD_BINARY:?}" "${TD_MPI_BINARY:?}" "${MPIEXEC:=mpirun}"
T=$(mktemp -d /tmp/td-test-mpi.XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT
export TRIBODYN_CACHE_DIR="$T/cache"
# root needs Open MPI's consent; two ranks on fewer cores need --oversubscribe
MPIRUN="$MPIEXEC --oversubscribe"
if [ "$(id -u)" -eq 0 ]; then
    MPIRUN="$MPIRUN --allow-run-as-root"
fi

# under AddressSanitizer (the asan preset), no leak check: Open MPI's
# components keep allocations past MPI_Finalize and are unloaded by then, so
# LeakSanitizer sees them as <unknown module> and no suppression can name
# them; the memory errors are still checked, and the leak check of the code
# tribodyn-mpi shares with tribodyn runs in the other tests
if [ -n "${ASAN_OPTIONS:-}" ]; then
    export ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0"
fi

if ldd "$TD_BINARY" | grep -q 'libmpi'; then
    fail "tribodyn links MPI: $(ldd "$TD_BINARY" | grep libmpi)"
fi

# ---- map: the same CSV, byte for byte ----
MAP="--x omega_e --x-from 0.6 --x-to 1.4 --x-steps 12 --y operating.backlash_um --y-from 40 --y-to 120 --y-steps 6
     --transient 60 --sampled 20"
# shellcheck disable=SC2086
"$TD_BINARY" map $MAP --csv "$T/one.csv" >"$T/one.txt" || fail "tribodyn map failed"
# shellcheck disable=SC2086
$MPIRUN -n 2 "$TD_MPI_BINARY" map $MAP --csv "$T/two.csv" >"$T/two.txt" 2>"$T/two.err" ||
    fail "mpirun -n 2 tribodyn-mpi map failed: $(cat "$T/two.err")"
cmp "$T/one.csv" "$T/two.csv" || fail "the map CSVs differ"
grep -q '2 ranks x' "$T/two.txt" || fail "the summary does not say the ranks: $(cat "$T/two.txt")"
echo "map 12 x 6: CSV identical ($(wc -l <"$T/one.csv") lines)"

# both directions, the compared model (one film table, shared through the
# cache), Lyapunov exponents, JSON: the same but for map_ms and estimate_s
MAP2="--x operating.backlash_um --x-from 40 --x-to 120 --x-steps 8 --y model.mesh_damping_ratio --y-from 0.02
      --y-to 0.1 --y-steps 5 --transient 60 --sampled 20 --model enhanced --compare conventional --continuation both
      --lyapunov"
# shellcheck disable=SC2086
$MPIRUN -n 2 "$TD_MPI_BINARY" map $MAP2 --csv "$T/two2.csv" --json >"$T/two2.json" 2>"$T/two2.err" ||
    fail "tribodyn-mpi map (both, compare) failed: $(cat "$T/two2.err")"
# shellcheck disable=SC2086
"$TD_BINARY" map $MAP2 --csv "$T/one2.csv" --json >"$T/one2.json" || fail "tribodyn map (both, compare) failed"
cmp "$T/one2.csv" "$T/two2.csv" || fail "the map CSVs (both, compare) differ"
untimed() { sed -e 's/"map_ms":[^,}]*//' -e 's/"estimate_s":[^,}]*//' "$1"; }
[ "$(untimed "$T/one2.json")" = "$(untimed "$T/two2.json")" ] || fail "the map JSON differs beyond the timings"
echo "map 8 x 5 both ways, compared, lyapunov: CSV and JSON identical"

# ---- sweep: both directions split over two ranks, one direction on rank 0 ----
for extra in "" "--direction up" "--continuation off" \
    "--model enhanced --compare conventional --param operating.backlash_um --from 40 --to 120 --steps 6"; do
    # shellcheck disable=SC2086
    set -- $extra
    case "$extra" in *--param*) S="--transient 60 --sampled 20" ;;
    *) S="--param omega_e --from 0.6 --to 1.4 --steps 15 --transient 60 --sampled 20" ;; esac
    # shellcheck disable=SC2086
    "$TD_BINARY" sweep $S "$@" --csv "$T/s1.csv" --poincare-csv "$T/p1.csv" >/dev/null ||
        fail "tribodyn sweep $extra failed"
    # shellcheck disable=SC2086
    $MPIRUN -n 2 "$TD_MPI_BINARY" sweep $S "$@" --csv "$T/s2.csv" --poincare-csv "$T/p2.csv" >/dev/null \
        2>"$T/s2.err" || fail "tribodyn-mpi sweep $extra failed: $(cat "$T/s2.err")"
    cmp "$T/s1.csv" "$T/s2.csv" || fail "the sweep CSVs differ ($extra)"
    cmp "$T/p1.csv" "$T/p2.csv" || fail "the Poincare CSVs differ ($extra)"
    echo "sweep ${extra:-both ways}: CSV identical"
done

# ---- a usage error is said once, by rank 0 ----
$MPIRUN -n 2 "$TD_MPI_BINARY" map --x omega_e >"$T/u.out" 2>"$T/u.err"
rc=$?
[ "$rc" -ne 0 ] || fail "a usage error exited 0"
[ "$(grep -c 'tribodyn map: needs' "$T/u.err")" -eq 1 ] || fail "the usage error is not said once: $(cat "$T/u.err")"

# ---- a rank that fails alone ----
# a preset that only rank 1 is given (as a node without the file would)
printf 'version = 1\n[operating]\nbacklash_um = -5\n' >"$T/bad.ini"
# shellcheck disable=SC2086
$MPIRUN -n 1 "$TD_MPI_BINARY" map $MAP --csv "$T/f1.csv" : -n 1 "$TD_MPI_BINARY" map $MAP --preset "$T/bad.ini" \
    --csv "$T/f1.csv" >"$T/f1.out" 2>"$T/f1.err"
rc=$?
[ "$rc" -ne 0 ] || fail "a preset refused on rank 1 exited 0"
grep -q '^\[rank 1\] tribodyn map: .*backlash_um' "$T/f1.err" || fail "rank 1's message is missing: $(cat "$T/f1.err")"
[ ! -e "$T/f1.csv" ] || fail "a failed job wrote its CSV"
# a film cache directory rank 1 cannot use: refused when the rows start
long="$T/$(printf '%0250d' 0)"
i=0
while [ $i -lt 17 ]; do long="$long/$(printf '%0250d' $i)"; i=$((i + 1)); done
# shellcheck disable=SC2086
$MPIRUN -n 1 "$TD_MPI_BINARY" map $MAP --csv "$T/f2.csv" : -n 1 -x TRIBODYN_CACHE_DIR="$long" "$TD_MPI_BINARY" map \
    $MAP --csv "$T/f2.csv" >"$T/f2.out" 2>"$T/f2.err"
rc=$?
[ "$rc" -ne 0 ] || fail "a film cache refused on rank 1 exited 0"
grep -q 'rank 1 of 2' "$T/f2.err" || fail "rank 1's message is missing: $(cat "$T/f2.err")"
[ ! -e "$T/f2.csv" ] || fail "a failed job wrote its CSV"
echo "a rank failing alone: exit $rc, its message, no CSV"

# ---- signals ----
BIG="--x omega_e --x-from 0.6 --x-to 1.4 --x-steps 40 --y operating.backlash_um --y-from 40 --y-to 120 --y-steps 40"
mkdir "$T/out"
ranks() { pgrep -f "^$TD_MPI_BINARY map $BIG" 2>/dev/null; }
# the state to wait for: every pid given catches SIGTERM (bit 15 of
# /proc/PID/status SigCgt), so its handler is in place and the signal is
# taken as the command's, not as the default death (a saturated machine
# may take seconds from exec to there)
catching() {
    [ -n "$1" ] || return 1
    for p in $1; do
        mask=$(sed -n 's/^SigCgt:[[:space:]]*//p' "/proc/$p/status" 2>/dev/null)
        [ -n "$mask" ] || return 1
        [ $(( 0x$mask & 0x4000 )) -ne 0 ] || return 1
    done
}
wait_ranks() {
    n=0
    while ! catching "$(ranks)" && [ $n -lt 600 ]; do sleep 0.1; n=$((n + 1)); done
}
# one rank interrupted (as srun forwards Ctrl-C, or scancel signals every task)
# shellcheck disable=SC2086
$MPIRUN -n 2 "$TD_MPI_BINARY" map $BIG --csv "$T/out/m.csv" >"$T/sig1.out" 2>"$T/sig1.err" &
job=$!
wait_ranks
one=$(ranks | tail -1)
[ -n "$one" ] || fail "no rank to interrupt"
kill -TERM "$one"
wait $job
rc=$?
[ "$rc" -eq 143 ] || fail "SIGTERM to one rank: exit $rc, expected 143: $(cat "$T/sig1.err")"
[ -z "$(ls -A "$T/out")" ] || fail "files left behind: $(ls -A "$T/out")"
[ -z "$(ranks)" ] || fail "ranks left running: $(ranks)"
grep -q 'cancelled' "$T/sig1.err" || fail "no word of the cancellation: $(cat "$T/sig1.err")"
echo "SIGTERM to one rank: every rank stopped, exit 143, nothing written"
# an idle rank interrupted while it waits (a sweep both ways on 3 ranks:
# rank 2 has nothing to do): the others stop too, and every rank exits 143
SW="--param omega_e --from 0.3 --to 1.5 --steps 2000"
sranks() { pgrep -f "^$TD_MPI_BINARY sweep $SW" 2>/dev/null; }
# shellcheck disable=SC2086
$MPIRUN -n 3 "$TD_MPI_BINARY" sweep $SW --csv "$T/out/s.csv" >"$T/sig3.out" 2>"$T/sig3.err" &
job=$!
n=0
while { [ "$(sranks | wc -l)" -lt 3 ] || ! catching "$(sranks)"; } && [ $n -lt 600 ]; do sleep 0.1; n=$((n + 1)); done
idle=""
for p in $(sranks); do
    r=$(tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')
    [ "$r" = 2 ] && idle=$p
done
[ -n "$idle" ] || fail "no rank 2 to interrupt"
kill -TERM "$idle"
wait $job
rc=$?
[ "$rc" -eq 143 ] || fail "SIGTERM to the idle rank of a sweep: exit $rc, expected 143: $(cat "$T/sig3.err")"
[ -z "$(ls -A "$T/out")" ] || fail "files left behind: $(ls -A "$T/out")"
[ -z "$(sranks)" ] || fail "sweep ranks left running"
echo "SIGTERM to an idle rank of a sweep: every rank stopped, exit 143, nothing written"
# mpirun interrupted (Ctrl-C): it sends SIGTERM to the ranks, SIGKILL a second later
# shellcheck disable=SC2086
$MPIRUN -n 2 "$TD_MPI_BINARY" map $BIG --csv "$T/out/m.csv" >"$T/sig2.out" 2>"$T/sig2.err" &
job=$!
wait_ranks
kill -INT $job
wait $job
rc=$?
[ "$rc" -ne 0 ] || fail "mpirun interrupted exited 0"
n=0
while [ -n "$(ranks)" ] && [ $n -lt 50 ]; do sleep 0.1; n=$((n + 1)); done
[ -z "$(ranks)" ] || fail "ranks left running after mpirun was interrupted"
[ -z "$(ls -A "$T/out")" ] || fail "files left behind: $(ls -A "$T/out")"
echo "SIGINT to mpirun: exit $rc, no rank left, nothing written"
echo "PASS"
