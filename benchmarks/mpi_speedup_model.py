#!/usr/bin/env python3
"""Speed-up model of the MPI executor (uq/mpi) for many ranks (docs/parallel.md).

An event-driven replay of rank 0's dispatcher: P ranks of one thread each ask
for chunks (uq::mpi::next_chunk: a share of what remains, at least MIN_CHUNK,
at most 512 samples), each chunk costs the sum of its flights' times (flight
costs drawn between 0.6 and 1.8 times the mean, the 3x spread of short and long
cables, from a fixed seed), and every request waits one round trip plus, at
worst, the dispatcher's longest sleep between polls (2 ms). After the last chunk, every
outcome (bytes per sample as packed by uq/mpi/executor.cpp) is broadcast.

  benchmarks/mpi_speedup_model.py FLIGHT_S [--flights N] [--ranks P ...]
      [--latency S] [--bandwidth BYTES_PER_S] [--startup S] [--outputs K]

FLIGHT_S is the measured mean cost of one flight on one core (from
benchmarks/mpi_scaling.sh: the plain run's wall time over its flights).
"""
import argparse
import heapq
import math
import random

MAX_CHUNK = 512
POLL_S = 2e-3


def next_chunk(remaining, ranks, min_chunk, max_chunk=MAX_CHUNK):
    # Mirrors uq::mpi::next_chunk.
    share = remaining // (2 * max(ranks, 1))
    return min(remaining, min(max(share, max(min_chunk, 1)), max_chunk))


def model(flight_s, n, p, latency, bandwidth, startup, outputs, min_chunk=2, seed=1):
    rng = random.Random(seed)
    cost = [flight_s * rng.uniform(0.6, 1.8) for _ in range(n)]
    scale = flight_s * n / sum(cost)  # keep the mean exactly flight_s
    cost = [c * scale for c in cost]
    next_sample, chunks = 0, 0
    ready = [(0.0, r) for r in range(p)]  # (time the rank asks, rank)
    heapq.heapify(ready)
    finish = 0.0
    while ready:
        t, r = heapq.heappop(ready)
        t += 2 * latency + POLL_S  # request, dispatcher's poll, reply
        if next_sample >= n:
            finish = max(finish, t)
            continue
        k = next_chunk(n - next_sample, p, min_chunk)
        work = sum(cost[next_sample:next_sample + k])
        next_sample += k
        chunks += 1
        heapq.heappush(ready, (t + work, r))
    per_sample = 8 + 8 + 8 * outputs + 1  # index, width, outputs, cached flag
    broadcast = math.ceil(math.log2(max(p, 2))) * (n * per_sample / bandwidth + latency)
    return startup + finish + broadcast, chunks


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("flight_s", type=float)
    ap.add_argument("--flights", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 8, 64])
    ap.add_argument("--latency", type=float, default=50e-6, help="one-way message latency [s]")
    ap.add_argument("--bandwidth", type=float, default=1.25e9, help="[bytes/s] (10 Gb/s)")
    ap.add_argument("--startup", type=float, default=1.0, help="launcher and MPI_Init [s]")
    ap.add_argument("--outputs", type=int, default=2)
    a = ap.parse_args()
    print("| flights | ranks | chunks | predicted wall [s] | speed-up | efficiency |")
    print("|---|---|---|---|---|---|")
    for n in a.flights:
        serial = a.flight_s * n
        for p in a.ranks:
            t, chunks = model(a.flight_s, n, p, a.latency, a.bandwidth, a.startup, a.outputs)
            if p == 1:
                t, chunks = serial, 0  # one rank: the threaded path, no launcher
            print(f"| {n:,} | {p} | {chunks:,} | {t:.2f} | {serial / t:.1f} | "
                  f"{100 * serial / t / p:.0f} % |")


if __name__ == "__main__":
    main()
