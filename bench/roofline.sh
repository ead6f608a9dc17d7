#!/usr/bin/env bash
# This machine's ceilings for the roofline (docs/BENCHMARKS.md §11): core clock, scalar and AVX2
# floating-point peaks, square-root and division throughput, STREAM triad bandwidth from L1 to
# main memory, at 1 and 2 threads; and the floor of a two-thread step (a barrier, a cache line
# between the cores, the exchange of a pile's interface). About 1 minute; run it on an otherwise
# idle machine.
#   bench/roofline.sh            -> JSON on stdout (also bench/out/roofline.json)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$ROOT/bench/out"
g++ -std=c++20 -O2 -march=native -ffp-contract=off -fopenmp -fno-math-errno "$ROOT/bench/roofline/probe.cpp" -o "$ROOT/bench/out/roofline_probe"
"$ROOT/bench/out/roofline_probe" | tee "$ROOT/bench/out/roofline.json"
