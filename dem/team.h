// Work one thread of an OpenMP team does while the others wait, in code that every thread of a
// team calls (or one thread outside a parallel region: the construct then binds to a team of
// one). OpenMP lets no exception leave a `single`, and a thread that threw alone would leave the
// others waiting at the next barrier; so the work's exception is caught, noted in a flag every
// thread reads after the single's barrier, and every thread throws std::bad_alloc — the only
// failure such work has here (its containers growing).
#pragma once

#include <new>

namespace demcal::dem {

/// Runs `work` on one thread; `failed` must be shared by the team (a member of the object the
/// team works on).
template <typename Work>
void on_one_thread(bool& failed, Work&& work) {
#pragma omp single
  {
    try {
      work();
      failed = false;
    } catch (...) {
      failed = true;
    }
  }
  if (failed) throw std::bad_alloc();
}

}  // namespace demcal::dem
