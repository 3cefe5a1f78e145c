#!/usr/bin/env bash
# Parallel efficiency of the MPI executor (issue 17), as tabulated in
# docs/parallel.md: a 10,000-flight `gsashape mc` plainly (1 thread), under
# mpirun at 1 rank (the MPI path's overhead) and at 2 ranks (1 thread each),
# repeated REPEATS times (default 3) in alternation, so that the machine's
# load drifts over all variants alike. Prints one CSV line per run: the whole
# command's wall and user time, and the command's own wall time from its JSON
# (without the launcher's start-up and MPI_Init).
#   benchmarks/mpi_scaling.sh [BINARY] [SAMPLES]
set -uo pipefail
bin=${1:-build/bin/gsashape}
samples=${2:-10000}
repeats=${REPEATS:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpirun=(mpirun --oversubscribe --bind-to none)
args=(mc --samples "$samples" --seed 1 --threads 1 --json)
echo "variant,repeat,wall_s,user_s,command_wall_s,load1"
run() {  # name, command...
  local name=$1; shift
  local load1; load1=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -f "%e %U" -o /tmp/mpi_scaling.time "$@" > /tmp/mpi_scaling.json 2>/dev/null || {
    echo "$name,$r,failed,,,$load1"; return; }
  read -r wall user < /tmp/mpi_scaling.time
  # The command's own wall time (its JSON): without the launcher and MPI_Init.
  local own; own=$(python3 -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["wall_time_s"], 2))' /tmp/mpi_scaling.json)
  echo "$name,$r,$wall,$user,$own,$load1"
}
for r in $(seq 1 "$repeats"); do
  run plain "$bin" "${args[@]}"
  run mpi_1_rank "${mpirun[@]}" -np 1 "$bin" "${args[@]}"
  run mpi_2_ranks "${mpirun[@]}" -np 2 "$bin" "${args[@]}"
done
