// The four-lane contact law built for AVX2 (lanes.h); dem/CMakeLists.txt compiles this file with
// -mavx2 (and, like every file, without fused multiply-adds). Called only where the processor
// has AVX2.
#include "dem/contact/lanes.h"

#if defined(__x86_64__)
#include <immintrin.h>

namespace demcal::dem::lanes {

namespace {
#include "dem/contact/lanes_kernel.inc"
}  // namespace

const Kernels& avx2_kernels() {
  static const Kernels k{&run_pairs, &run_walls};
  return k;
}

}  // namespace demcal::dem::lanes
#endif
