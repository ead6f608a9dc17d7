// The four-lane pair law built for AVX2 (lanes.h); dem/CMakeLists.txt compiles this file with
// -mavx2 and without fused multiply-adds. Called only where the processor has AVX2.
#include "dem/contact/lanes.h"

#if defined(__x86_64__)
#include <immintrin.h>

namespace demcal::dem::lanes {

namespace {
#include "dem/contact/lanes_kernel.inc"
}  // namespace

void run_avx2(const Arrays& a, const int* pairs, int n) { run_lanes(a, pairs, n); }

}  // namespace demcal::dem::lanes
#endif
