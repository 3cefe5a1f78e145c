#!/usr/bin/env bash
# Kills MPI rank 1 in the middle of a cached `mc` run and checks what the user
# is promised: a failed exit, a message naming the samples in flight, and a
# cache that keeps every flight that finished, which a plain rerun then reuses.
# Usage: kill_rank.sh BIN WORK_DIR MPIRUN...
set -u
bin=$1 work=$2
shift 2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
# KILL_RANK_SAMPLES (default 500) base samples of 4 flights each (two inputs);
# the sanitizer build asks for fewer (tests/uq/mpi/CMakeLists.txt).
samples=${KILL_RANK_SAMPLES:-500}
flights=$((4 * samples))
args=(mc --samples "$samples" --seed 11 --threads 1 --cache run.cache --json)

"$@" -np 2 "$bin" "${args[@]}" > out.json 2> err.txt &
launcher=$!
# Rank 1 is the gsashape process whose environment says so.
victim=""
for _ in $(seq 1 600); do
  for p in $(pgrep -f "$bin mc --samples $samples " || true); do
    if tr '\0' '\n' < /proc/"$p"/environ 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then
      victim=$p
    fi
  done
  # Wait until some flights are in the cache, so the kill is mid-run.
  if [ -n "$victim" ] && [ -f run.cache ] && [ "$(wc -l < run.cache)" -gt 200 ]; then break; fi
  sleep 0.05
done
[ -n "$victim" ] || { echo "FAIL: no rank 1 found"; kill "$launcher"; exit 1; }
# What the cache held when the rank died: none of it may be lost. (Rank 0 writes
# finished chunks whole, so the count may stay exactly there after the kill.)
before=$(( $(wc -l < run.cache) - 1 ))
kill -9 "$victim"
wait "$launcher"
rc=$?
echo "launcher exit: $rc"
cat err.txt
fail=0
[ "$rc" -ne 0 ] || { echo "FAIL: the run did not fail"; fail=1; }
grep -q "was flying samples" err.txt || { echo "FAIL: no message naming the samples in flight"; fail=1; }
kept=$(( $(wc -l < run.cache) - 1 ))
echo "flights kept in the cache: $kept"
[ "$kept" -ge "$before" ] && [ "$kept" -ge 200 ] ||
  { echo "FAIL: the cache lost finished flights ($before before the kill)"; fail=1; }
[ "$kept" -lt "$flights" ] || { echo "FAIL: the kill was not mid-run"; fail=1; }
# A threaded rerun resumes from the cache and completes.
"$bin" "${args[@]}" > resumed.json 2> resumed.err || { echo "FAIL: resume failed"; cat resumed.err; fail=1; }
grep -q "\"cached\": *$kept" resumed.json || { echo "FAIL: the rerun did not reuse $kept flights"; fail=1; }
exit $fail
