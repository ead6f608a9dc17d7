// This machine's ceilings for the roofline of docs/BENCHMARKS.md §11: the core clock, the
// floating-point peaks (scalar add + multiply, AVX2 fused multiply-add), the throughput of the
// two long-latency operations the contact law leans on (square root, division), and memory
// bandwidth (STREAM triad) from the caches to main memory; and what a step costs two threads
// that share a pile, before any work: a barrier, a cache line's trip from one core to the other,
// and a step reduced to its exchange (§17). One JSON object on stdout.
//
// Each kernel runs enough work for about 0.2 s and reports the best of five runs (a probe of a
// ceiling takes the fastest repetition; the slow ones are the machine's other work). Built by
// bench/roofline.sh with -O2 -march=native.
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

double seconds_of(auto&& f) {
  double best = 1e300;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

volatile double g_sink;  // keeps every kernel's result alive

// A chain of dependent integer additions, one cycle each: cycles per second.
double clock_hz() {
  const std::int64_t n = 200'000'000;
  const double t = seconds_of([&] {
    std::int64_t x = 0, y = 1;
    for (std::int64_t i = 0; i < n; i += 8) {
      asm volatile(
          "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\t"
          "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0"
          : "+r"(x)
          : "r"(y));
    }
    g_sink = static_cast<double>(x);
  });
  return static_cast<double>(n) / t;
}

#define DEMCAL_CHAINS(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11)

// Scalar multiply and add on 12 independent chains, in registers (no fusion, no vectors):
// flop/s. A chain's multiply waits for its add, so 12 chains keep every pipe busy.
[[gnu::optimize("no-tree-vectorize", "no-tree-slp-vectorize")]] double scalar_peak() {
  const std::int64_t n = 40'000'000;
  const double t = seconds_of([&] {
#define DECL(k) double a##k = 1.0 + 1e-9 * k;
    DEMCAL_CHAINS(DECL)
#undef DECL
    double m = 0.999999999, c = 1e-9;
    asm volatile("" : "+x"(m), "+x"(c));
    for (std::int64_t i = 0; i < n; ++i) {
#define STEP(k) a##k = a##k * m + c;
      DEMCAL_CHAINS(STEP)
#undef STEP
    }
#define SUM(k) +a##k
    g_sink = 0.0 DEMCAL_CHAINS(SUM);
#undef SUM
  });
  return 2.0 * 12 * static_cast<double>(n) / t;
}

// AVX2 fused multiply-add on 12 independent 4-wide chains in registers: flop/s (2 per lane and
// FMA).
double avx2_fma_peak() {
  const std::int64_t n = 40'000'000;
  const double t = seconds_of([&] {
#define DECL(k) __m256d a##k = _mm256_set1_pd(1.0 + 1e-9 * k);
    DEMCAL_CHAINS(DECL)
#undef DECL
    __m256d m = _mm256_set1_pd(0.999999999), c = _mm256_set1_pd(1e-9);
    asm volatile("" : "+x"(m), "+x"(c));
    for (std::int64_t i = 0; i < n; ++i) {
#define STEP(k) a##k = _mm256_fmadd_pd(a##k, m, c);
      DEMCAL_CHAINS(STEP)
#undef STEP
    }
    __m256d s = a0;
#define SUM(k) s = _mm256_add_pd(s, a##k);
    DEMCAL_CHAINS(SUM)
#undef SUM
    double out[4];
    _mm256_storeu_pd(out, s);
    g_sink = out[0] + out[1] + out[2] + out[3];
  });
  return 2.0 * 4 * 12 * static_cast<double>(n) / t;
}

// Scalar square roots (or divisions) on 8 independent operands: operations per second.
template <bool kSqrt>
[[gnu::optimize("no-tree-vectorize")]] double long_op_rate() {
  const std::int64_t n = 20'000'000;
  const double t = seconds_of([&] {
    double a[8];
    for (int k = 0; k < 8; ++k) a[k] = 2.0 + k;
    for (std::int64_t i = 0; i < n; ++i) {
      for (int k = 0; k < 8; ++k) {
        double v = a[k];
        asm volatile("" : "+x"(v));
        double r;
        if constexpr (kSqrt) {
          r = __builtin_sqrt(v);
        } else {
          r = 1.0 / v;
        }
        asm volatile("" : "+x"(r));
        g_sink = r;  // independent of the next iteration: throughput, not latency
      }
    }
  });
  return 8.0 * static_cast<double>(n) / t;
}

// STREAM triad a = b + s c over arrays of `bytes` each, `threads` threads: bytes/s counted as
// STREAM does (24 per element: two reads and a write).
double triad(std::size_t bytes, int threads) {
  const std::size_t n = bytes / sizeof(double);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const std::size_t reps = std::max<std::size_t>(1, (std::size_t{1} << 31) / (24 * n));
  const double t = seconds_of([&] {
#pragma omp parallel num_threads(threads)
    for (std::size_t r = 0; r < reps; ++r) {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
      asm volatile("" ::"r"(a.data()) : "memory");
    }
  });
  g_sink = a[n / 2];
  return 24.0 * static_cast<double>(n) * static_cast<double>(reps) / t;
}

// A cache line's trip from one core to the other: two threads pass a counter back and forth,
// each waiting for the other's store (ns one way).
double line_trip_ns() {
  const int n = 200'000;
  std::atomic<int> turn{0};
  const double t = seconds_of([&] {
    turn.store(0);
#pragma omp parallel num_threads(2)
    {
      const int me = omp_get_thread_num();
      for (int i = 0; i < n; ++i) {
        while (turn.load(std::memory_order_acquire) != 2 * i + me) {
        }
        turn.store(2 * i + me + 1, std::memory_order_release);
      }
    }
  });
  return t / (2.0 * n) * 1e9;
}

struct alignas(64) Line {
  double d[8];
};

// A step of a pile shared by two threads, reduced to its synchronisation (µs a step): each
// thread writes its `lines` lines (the state of its bodies at the interface), and the other
// reads them. `barriers` 2: barrier, each thread reads the other's lines and writes as many lines
// of results for it, barrier, each reads the results meant for it (a pair across the interface
// computed once). `barriers` 1: the state in two buffers by the step's parity, one barrier, each
// reads the other's lines (a pair across computed on both sides: no results return).
double step_floor_us(int lines, int barriers) {
  const int steps = 20'000;
  std::vector<Line> state[2][2], result[2];
  for (int t = 0; t < 2; ++t) {
    state[t][0].assign(lines + 1, Line{});
    state[t][1].assign(lines + 1, Line{});
    result[t].assign(lines + 1, Line{});
  }
  double sink[2] = {0, 0};
  const double t = seconds_of([&] {
#pragma omp parallel num_threads(2)
    {
      const int me = omp_get_thread_num(), other = 1 - me;
      double acc = 0;
      for (int s = 0; s < steps; ++s) {
        const int b = barriers == 1 ? s & 1 : 0;
        for (int k = 0; k < lines; ++k) state[me][b][k].d[0] = s + k + acc * 1e-300;
#pragma omp barrier
        if (barriers == 1) {
          for (int k = 0; k < lines; ++k) acc += state[other][b][k].d[0];
          continue;
        }
        for (int k = 0; k < lines; ++k) result[other][k].d[0] = 0.5 * state[other][b][k].d[0];
#pragma omp barrier
        for (int k = 0; k < lines; ++k) acc += result[me][k].d[0];
      }
      sink[me] = acc;
    }
  });
  g_sink = sink[0] + sink[1];
  return t / steps * 1e6;
}

}  // namespace

int main() {
  const double hz = clock_hz();
  std::printf("{\n  \"clock_ghz\": %.3f,\n", hz / 1e9);
  std::printf("  \"scalar_mul_add_gflops\": %.2f,\n", scalar_peak() / 1e9);
  std::printf("  \"avx2_fma_gflops\": %.2f,\n", avx2_fma_peak() / 1e9);
  std::printf("  \"scalar_sqrt_per_ns\": %.3f,\n", long_op_rate<true>() / 1e9);
  std::printf("  \"scalar_div_per_ns\": %.3f,\n", long_op_rate<false>() / 1e9);
  std::printf("  \"triad_gb_s\": {");
  const std::size_t sizes[] = {16u << 10, 256u << 10, 4u << 20, 256u << 20};
  const char* names[] = {"16KiB", "256KiB", "4MiB", "256MiB"};
  for (int k = 0; k < 4; ++k) {
    std::printf("%s\"%s_1t\": %.1f, \"%s_2t\": %.1f", k ? ", " : "", names[k], triad(sizes[k], 1) / 1e9, names[k],
                triad(sizes[k], 2) / 1e9);
  }
  std::printf("},\n");
  std::printf("  \"two_threads\": {\"line_trip_ns\": %.1f, \"step_floor_us\": {", line_trip_ns());
  const int lines[] = {0, 32, 64, 128, 256};
  for (int barriers = 2; barriers >= 1; --barriers) {
    std::printf("%s\"%d_barriers\": {", barriers == 2 ? "" : ", ", barriers);
    for (int k = 0; k < 5; ++k) std::printf("%s\"%d\": %.2f", k ? ", " : "", lines[k], step_floor_us(lines[k], barriers));
    std::printf("}");
  }
  std::printf("}}\n}\n");
  return 0;
}
