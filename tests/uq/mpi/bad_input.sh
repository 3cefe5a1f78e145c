#!/usr/bin/env bash
# Bad input under mpirun: exit 2, rank 0's one-line message exactly once (the
# other ranks are silent), nothing on stdout. Usage: bad_input.sh BIN MPIRUN...
set -u
bin=$1; shift
out=$("$@" -np 2 "$bin" mc --samples 0 2> >(cat > /tmp/gsashape-mpi-bad.$$) ); rc=$?
sleep 0.2
err=$(cat /tmp/gsashape-mpi-bad.$$); rm -f /tmp/gsashape-mpi-bad.$$
echo "exit $rc"; echo "$err"
fail=0
[ "$rc" -eq 2 ] || { echo "FAIL: expected exit 2"; fail=1; }
[ -z "$out" ] || { echo "FAIL: stdout not empty"; fail=1; }
[ "$(grep -c '^gsashape: --samples = 0' <<< "$err")" -eq 1 ] || { echo "FAIL: message not exactly once"; fail=1; }
exit $fail
