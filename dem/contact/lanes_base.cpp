// The four-lane pair law for the baseline instruction set (lanes.h), and the choice of build.
#include "dem/contact/lanes.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace demcal::dem::lanes {

#if defined(__x86_64__)
void run_avx2(const Arrays& a, const int* pairs, int n);  // lanes_avx2.cpp
#endif

namespace {
#include "dem/contact/lanes_kernel.inc"
}  // namespace

Kernel baseline_kernel() { return &run_lanes; }

Kernel kernel() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) return &run_avx2;
#endif
  return &run_lanes;
}

}  // namespace demcal::dem::lanes
