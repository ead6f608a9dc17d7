// The four-lane contact law for the baseline instruction set (lanes.h), and the choice of build.
#include "dem/contact/lanes.h"

#if defined(__x86_64__) || defined(__SSE2__)
#include <immintrin.h>
#endif

namespace demcal::dem::lanes {

#if defined(__x86_64__)
const Kernels& avx2_kernels();  // lanes_avx2.cpp
#endif

namespace {
#include "dem/contact/lanes_kernel.inc"
}  // namespace

const Kernels& baseline_kernels() {
  static const Kernels k{&run_pairs, &run_walls};
  return k;
}

const Kernels& kernels() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) return avx2_kernels();
#endif
  return baseline_kernels();
}

}  // namespace demcal::dem::lanes
