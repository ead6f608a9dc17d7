// The body of the four-lane contact law (lanes.h), included by lanes_base.cpp and lanes_avx2.cpp
// inside an unnamed namespace, after <immintrin.h> and lanes.h. Each line follows the scalar
// line of World::pair_forces or of a kernel in this folder that it reproduces; the comments
// name them.

static_assert(demcal::dem::lanes::kWidth == 4, "the kernel is written for lanes of four");
#pragma GCC diagnostic ignored "-Wpsabi"  // the lane functions are always inlined: no call passes a vector
typedef double D4 __attribute__((vector_size(32)));
typedef decltype(D4{} > D4{}) M4;  // a lane mask: all ones or zero

[[gnu::always_inline]] inline D4 splat(double s) { return D4{s, s, s, s}; }

[[gnu::always_inline]] inline D4 sqrt4(D4 a) {
#if defined(__AVX__)
  return reinterpret_cast<D4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
#elif defined(__SSE2__)
  typedef double D2 __attribute__((vector_size(16)));
  const D2 lo = reinterpret_cast<D2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(D2{a[0], a[1]})));
  const D2 hi = reinterpret_cast<D2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(D2{a[2], a[3]})));
  return D4{lo[0], lo[1], hi[0], hi[1]};
#else  // another processor: the correctly rounded root lane by lane
  return D4{__builtin_sqrt(a[0]), __builtin_sqrt(a[1]), __builtin_sqrt(a[2]), __builtin_sqrt(a[3])};
#endif
}

/// Lane by lane m ? a : b.
[[gnu::always_inline]] inline D4 pick(M4 m, D4 a, D4 b) { return m ? a : b; }

struct V3 {
  D4 x, y, z;
};
[[gnu::always_inline]] inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
[[gnu::always_inline]] inline V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
[[gnu::always_inline]] inline V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
[[gnu::always_inline]] inline V3 operator*(D4 s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline V3 pick(M4 m, const V3& a, const V3& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}
/// Eigen's order for a 3-vector: (x + y) + z.
[[gnu::always_inline]] inline D4 dot(const V3& a, const V3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
[[gnu::always_inline]] inline V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Four lanes of a[idx[l] * stride + off].
[[gnu::always_inline]] inline D4 gather(const double* a, const int* idx, int stride, int off) {
  return D4{a[idx[0] * stride + off], a[idx[1] * stride + off], a[idx[2] * stride + off], a[idx[3] * stride + off]};
}
/// Four lanes of the 3-vectors at a + idx[l] * stride: each one's (x, y) in one 16-byte load,
/// put in place by shuffles, and its z.
[[gnu::always_inline]] inline V3 gather3(const double* a, const int* idx, int stride = 3) {
  typedef double D2 __attribute__((vector_size(16)));
  typedef long long I4 __attribute__((vector_size(32)));
  D2 xy[4];
  for (int l = 0; l < 4; ++l) __builtin_memcpy(&xy[l], a + static_cast<long>(idx[l]) * stride, sizeof(D2));
  const D4 even = __builtin_shufflevector(xy[0], xy[2], 0, 1, 2, 3);  // x0 y0 x2 y2
  const D4 odd = __builtin_shufflevector(xy[1], xy[3], 0, 1, 2, 3);   // x1 y1 x3 y3
  return {__builtin_shuffle(even, odd, I4{0, 4, 2, 6}), __builtin_shuffle(even, odd, I4{1, 5, 3, 7}),
          gather(a, idx, stride, 2)};
}
[[gnu::always_inline]] inline void scatter3(double* a, const int* idx, int stride, int off, const V3& v) {
  for (int l = 0; l < 4; ++l) {
    double* q = a + static_cast<long>(idx[l]) * stride + off;
    q[0] = v.x[l];
    q[1] = v.y[l];
    q[2] = v.z[l];
  }
}

/// The four lanes' vectors (x_l, y_l, z_l, 0) of v, by shuffles in registers (extracting the
/// lanes one double at a time went through the stack, where a 16-byte load of two 8-byte
/// stores waits for them to reach the cache).
[[gnu::always_inline]] inline void by_lane(const V3& v, D4 out[4]) {
  typedef long long I4 __attribute__((vector_size(32)));
  const D4 zero = splat(0.0);
  const D4 xy_even = __builtin_shuffle(v.x, v.y, I4{0, 4, 2, 6});  // x0 y0 x2 y2
  const D4 xy_odd = __builtin_shuffle(v.x, v.y, I4{1, 5, 3, 7});   // x1 y1 x3 y3
  const D4 z_even = __builtin_shuffle(v.z, zero, I4{0, 4, 2, 6});  // z0 0 z2 0
  const D4 z_odd = __builtin_shuffle(v.z, zero, I4{1, 5, 3, 7});   // z1 0 z3 0
  out[0] = __builtin_shuffle(xy_even, z_even, I4{0, 1, 4, 5});
  out[1] = __builtin_shuffle(xy_odd, z_odd, I4{0, 1, 4, 5});
  out[2] = __builtin_shuffle(xy_even, z_even, I4{2, 3, 6, 7});
  out[3] = __builtin_shuffle(xy_odd, z_odd, I4{2, 3, 6, 7});
}
/// p[0..3) += / −= a lane's (x, y, z, 0).
[[gnu::always_inline]] inline void add3(double* p, D4 v) {
  p[0] += v[0];
  p[1] += v[1];
  p[2] += v[2];
}
[[gnu::always_inline]] inline void sub3(double* p, D4 v) {
  p[0] -= v[0];
  p[1] -= v[1];
  p[2] -= v[2];
}

using demcal::dem::lanes::Arrays;
using demcal::dem::lanes::LawConstants;
using demcal::dem::lanes::WallContact;

/// The law's constants of each lane's species pair.
struct LawLanes {
  D4 E_star, beta, G_star, mu_s, mu_r, rolling;
};
[[gnu::always_inline]] inline LawLanes constants(const LawConstants* const* L) {
  if (L[0] == L[1] && L[1] == L[2] && L[2] == L[3]) {  // one species pair: a pile of one shape
    const LawConstants& c = *L[0];
    return {splat(c.E_star), splat(c.beta), splat(c.G_star), splat(c.mu_s), splat(c.mu_r), splat(c.rolling)};
  }
  auto lanes = [&](double LawConstants::*k) { return D4{L[0]->*k, L[1]->*k, L[2]->*k, L[3]->*k}; };
  return {lanes(&LawConstants::E_star), lanes(&LawConstants::beta), lanes(&LawConstants::G_star),
          lanes(&LawConstants::mu_s),   lanes(&LawConstants::mu_r), lanes(&LawConstants::rolling)};
}

/// What the law needs beyond the constants: ContactGeometry's fields, ω_i − ω_j for the rolling
/// row (ω_i on a wall) and the spring δ_t, read and written.
struct LawInput {
  V3 n;
  D4 delta, R_star, m_star;
  V3 v_rel, w_rel;
  D4 lever_i, lever_j, inv_I_i, inv_I_j;
};
struct LawOutput {
  V3 force, roll_i, roll_j;
};

[[gnu::always_inline]] inline bool every(M4 m) { return m[0] && m[1] && m[2] && m[3]; }

/// compute_contact (model.h) for the rows the lanes serve.
[[gnu::always_inline]] inline LawOutput law(const LawLanes& C, const LawInput& g, V3& dt_spring, D4 dt) {
  const D4 zero = splat(0.0);
  // Hertz (normal_hertz.h), with the root Mindlin shares.
  const D4 root = sqrt4(g.R_star * g.delta);
  const D4 S_n = (splat(2.0) * C.E_star) * root;
  const D4 F_el = (S_n * g.delta) * splat(2.0 / 3.0);
  // EDEM normal damping (damping_edem.h).
  const D4 v_n = dot(g.v_rel, g.n);
  const D4 beta_k = splat(1.8257418583505538) * C.beta;
  const D4 gamma_n = beta_k * sqrt4(S_n * g.m_star);
  const D4 F_n = F_el - gamma_n * v_n;

  // Mindlin (tangential_mindlin.h).
  const D4 S_t = (splat(8.0) * C.G_star) * root;
  const V3 v_t = g.v_rel - v_n * g.n;
  const D4 len0 = sqrt4(dot(dt_spring, dt_spring));
  {
    const V3 turned = dt_spring - dot(dt_spring, g.n) * g.n;
    const D4 len1 = sqrt4(dot(turned, turned));
    const D4 scale = pick(len1 > zero, len0 / len1, zero);
    dt_spring = pick(len0 > zero, scale * turned, dt_spring);
  }
  dt_spring = dt_spring + dt * v_t;
  const D4 gamma_t = beta_k * sqrt4(S_t * g.m_star);
  const V3 F_damp = (-gamma_t) * v_t;
  V3 F_t = (-S_t) * dt_spring + F_damp;
  const D4 F_max = C.mu_s * F_el;
  const D4 F_sq = dot(F_t, F_t);
  // |F_t| = √F_sq > F_max (the scalar code's test, with the correctly rounded root) cannot hold
  // where F_sq < F_max² (1 − 2⁻⁴⁰) as computed, F_max² finite: the three roundings on the way
  // move neither side by more than 2⁻⁵¹ of it. A pile's contacts mostly stick, so most groups of
  // four skip the root; the others take the scalar code's test and cap.
  const D4 F_max_sq = F_max * F_max;
  const M4 sticks = (F_sq < F_max_sq * splat(1.0 - 0x1p-40)) & (F_max_sq <= splat(__DBL_MAX__));
  if (!every(sticks)) {
    const D4 F_mag = sqrt4(F_sq);
    const M4 slides = F_mag > F_max;
    if (slides[0] || slides[1] || slides[2] || slides[3]) {
      const V3 F_capped = (F_max / F_mag) * F_t;
      const V3 reset = pick(S_t > zero, (splat(1.0) / S_t) * (F_damp - F_capped), V3{zero, zero, zero});
      F_t = pick(slides, F_capped, F_t);
      dt_spring = pick(slides, reset, dt_spring);
    }
  }

  // cdt rolling resistance (rolling_cdt.h); zero where it is off.
  LawOutput out{F_n * g.n + F_t, {zero, zero, zero}, {zero, zero, zero}};  // the force: model.h
  const M4 rolling = C.rolling > zero;
  if (rolling[0] || rolling[1] || rolling[2] || rolling[3]) {
    const V3 w_roll = g.w_rel - dot(g.w_rel, g.n) * g.n;
    const D4 w_mag = sqrt4(dot(w_roll, w_roll));
    const D4 rate = dt * (g.lever_i * g.inv_I_i + g.lever_j * g.inv_I_j);
    D4 M = C.mu_r * F_el;
    const D4 limit = w_mag / rate;
    M = pick(rate > zero, pick(limit < M, limit, M), M);  // std::min(M, limit)
    const V3 w_hat = (splat(1.0) / w_mag) * w_roll;
    const M4 on = rolling & ~(w_mag <= zero);
    out.roll_i = pick(on, ((-M) * g.lever_i) * w_hat, out.roll_i);
    out.roll_j = pick(on, (M * g.lever_j) * w_hat, out.roll_j);
  }
  return out;
}

[[gnu::always_inline]] inline M4 all_set(const char* flag, const int* idx) {
  return M4{flag[idx[0]], flag[idx[1]], flag[idx[2]], flag[idx[3]]} != 0;
}

/// lever_to_centre (world.cpp): r − δ/2 for a sphere, |arm| for a clump.
[[gnu::always_inline]] inline D4 lever_to_centre(M4 sphere, D4 r_less, const V3& arm) {
  return every(sphere) ? r_less : pick(sphere, r_less, sqrt4(dot(arm, arm)));
}

/// kSpheres: every body is one sphere at its centre of mass, so a sub-sphere's slot is its body's
/// and its position is its body's, to the bit (World::kick_and_drift copies it).
/// kSlots: Arrays::slot_side is set (a team's lanes adding onto the bodies).
template <int kLever, bool kSpheres, bool kSlots>
[[gnu::always_inline]] inline void four_pairs(const Arrays& A, const int* P, int lanes_used) {
  int I[4], J[4], BI[4], BJ[4];
  const LawConstants* L[4];
  for (int l = 0; l < 4; ++l) {
    I[l] = A.pair_ij[2 * P[l]];
    J[l] = A.pair_ij[2 * P[l] + 1];
    BI[l] = kSpheres ? I[l] : A.sub_body[I[l]];
    BJ[l] = kSpheres ? J[l] : A.sub_body[J[l]];
    L[l] = &A.law[A.species[BI[l]] * A.n_species + A.species[BJ[l]]];
  }
  // Geometry (World::pair_forces).
  LawInput g;
  const V3 xi = gather3(A.sub_x, I), xj = gather3(A.sub_x, J);
  const D4 r_i = gather(A.sub_r, I, 1, 0), r_j = gather(A.sub_r, J, 1, 0);
  const V3 d = xi - xj;
  const D4 dist = sqrt4(dot(d, d));
  g.n = (splat(1.0) / dist) * d;  // d * (1 / dist)
  g.delta = (r_i + r_j) - dist;
  g.R_star = gather(A.pair_star, P, 2, 0);
  g.m_star = gather(A.pair_star, P, 2, 1);
  const D4 r_less = r_i - splat(0.5) * g.delta;  // r_i − δ/2
  const V3 c = xi - r_less * g.n;                // contact point
  const V3 arm_i = c - (kSpheres ? xi : gather3(A.x, BI)), arm_j = c - (kSpheres ? xj : gather3(A.x, BJ));
  const V3 w_i = gather3(A.w, BI), w_j = gather3(A.w, BJ);
  g.v_rel = (gather3(A.v, BI) + cross(w_i, arm_i)) - (gather3(A.v, BJ) + cross(w_j, arm_j));
  g.w_rel = w_i - w_j;
  if constexpr (kLever == 0 && kSpheres) {
    g.lever_i = r_less;
    g.lever_j = r_j - splat(0.5) * g.delta;
  } else if constexpr (kLever == 0) {
    g.lever_i = lever_to_centre(all_set(A.single_sphere, BI), r_less, arm_i);
    g.lever_j = lever_to_centre(all_set(A.single_sphere, BJ), r_j - splat(0.5) * g.delta, arm_j);
  } else if constexpr (kLever == 1) {
    g.lever_i = r_i;
    g.lever_j = r_j;
  } else {
    g.lever_i = g.lever_j = g.R_star;
  }
  g.inv_I_i = gather(A.inv_I_min, BI, 1, 0);
  g.inv_I_j = gather(A.inv_I_min, BJ, 1, 0);
  V3 dt_spring = gather3(A.hist, P);
  const LawOutput r = law(constants(L), g, dt_spring, splat(A.dt));
  // The torques about the centres (World::pair_forces).
  const V3 torque_i = cross(arm_i, r.force) + r.roll_i;
  const V3 torque_j = cross(arm_j, -r.force) + r.roll_j;
  scatter3(A.hist, P, 3, 0, dt_spring);
  if (A.f) {  // World::add_pair_result, lane after lane
    D4 F[4], Ti[4], Tj[4];
    by_lane(r.force, F);
    by_lane(torque_i, Ti);
    by_lane(torque_j, Tj);
    if constexpr (!kSlots) {  // one thread: both sides onto the bodies
      for (int l = 0; l < lanes_used; ++l) {
        add3(A.f + 3 * BI[l], F[l]);
        sub3(A.f + 3 * BJ[l], F[l]);
        add3(A.tau + 3 * BI[l], Ti[l]);
        add3(A.tau + 3 * BJ[l], Tj[l]);
      }
    } else {
      for (int l = 0; l < lanes_used; ++l) {
        const int slot = A.slot_side[P[l]];
        if (slot != 0) {  // a side for the body's own thread to add after the pairs
          double* q = A.result + static_cast<long>(P[l]) * 9;
          for (int k = 0; k < 3; ++k) {
            q[k] = F[l][k];
            q[3 + k] = Ti[l][k];
            q[6 + k] = Tj[l][k];
          }
        }
        if (!(slot & 1)) {
          add3(A.f + 3 * BI[l], F[l]);
          add3(A.tau + 3 * BI[l], Ti[l]);
        }
        if (!(slot & 2)) {
          sub3(A.f + 3 * BJ[l], F[l]);
          add3(A.tau + 3 * BJ[l], Tj[l]);
        }
      }
    }
    return;
  }
  scatter3(A.result, P, 9, 0, r.force);
  scatter3(A.result, P, 9, 3, torque_i);
  scatter3(A.result, P, 9, 6, torque_j);
}

template <int kLever>
[[gnu::always_inline]] inline void four_walls(const Arrays& A, const WallContact* C, double* out) {
  int S[4], B[4], H[4], K[4];
  const LawConstants* L[4];
  for (int l = 0; l < 4; ++l) {
    S[l] = C[l].sub;
    K[l] = C[l].wall;
    B[l] = A.sub_body[S[l]];
    H[l] = S[l] * A.n_walls + K[l];
    L[l] = &A.wall_law[A.species[B[l]] * A.n_walls + K[l]];
  }
  // Geometry (World::wall_forces).
  const D4 zero = splat(0.0);
  LawInput g;
  auto hit = [&](int a) { return D4{C[0].hit[a], C[1].hit[a], C[2].hit[a], C[3].hit[a]}; };
  g.n = {hit(0), hit(1), hit(2)};
  const D4 r = gather(A.sub_r, S, 1, 0);
  g.delta = r - hit(3);
  g.R_star = r;
  g.m_star = gather(A.m, B, 1, 0);
  const D4 r_less = r - splat(0.5) * g.delta;
  const V3 c = gather3(A.sub_x, S) - r_less * g.n;
  const V3 arm = c - gather3(A.x, B);
  const V3 w = gather3(A.w, B);
  g.v_rel = (gather3(A.v, B) + cross(w, arm)) - gather3(A.wall_velocity, K);
  g.w_rel = w;  // ω_i − 0
  g.lever_i = kLever == 0 ? lever_to_centre(all_set(A.single_sphere, B), r_less, arm) : r;
  g.lever_j = zero;
  g.inv_I_i = gather(A.inv_I_min, B, 1, 0);
  g.inv_I_j = zero;
  V3 dt_spring = gather3(A.wall_hist, H);
  const LawOutput res = law(constants(L), g, dt_spring, splat(A.dt));
  scatter3(A.wall_hist, H, 3, 0, dt_spring);
  const int lane[4] = {0, 1, 2, 3};
  scatter3(out, lane, 6, 0, res.force);
  scatter3(out, lane, 6, 3, cross(arm, res.force) + res.roll_i);
}

template <int kLever, bool kSpheres, bool kSlots>
void all_pairs(const Arrays& a, const int* pairs, int n) {
  // With `prefetch`, the lines of the pairs kAhead places on that the lanes will read and write
  // and that no stream the hardware follows brings in: the history and constants at the
  // touching pairs' sparse slots, the second sphere's position, velocities and sums. In a large
  // pile they are scattered over more memory than the caches hold (the first sphere's lines come
  // in order and the hardware's own prefetch has them).
  constexpr int kAhead = 8;
  for (int k = 0; k < n; k += 4) {
    if (a.prefetch && k + kAhead + 4 <= n) {
      for (int l = 0; l < 4; ++l) {
        const int p = pairs[k + kAhead + l];
        const int j = a.pair_ij[2 * p + 1];
        const int bj = kSpheres ? j : a.sub_body[j];
        __builtin_prefetch(a.hist + static_cast<long>(p) * 3, 1);
        __builtin_prefetch(a.pair_star + 2 * p);
        __builtin_prefetch(a.sub_x + 3 * j);
        __builtin_prefetch(a.v + 3 * bj);
        __builtin_prefetch(a.w + 3 * bj);
        if (a.f) {
          __builtin_prefetch(a.f + 3 * bj, 1);
          __builtin_prefetch(a.tau + 3 * bj, 1);
        }
      }
    }
    four_pairs<kLever, kSpheres, kSlots>(a, pairs + k, n - k < 4 ? n - k : 4);
  }
}

template <int kLever>
void all_walls(const Arrays& a, const WallContact* c, double* out, int n) {
  for (int k = 0; k < n; k += 4) four_walls<kLever>(a, c + k, out + 6 * k);
}

template <bool kSpheres, bool kSlots>
void pairs_with_lever(const Arrays& a, const int* pairs, int n) {
  switch (a.lever) {
    case 0: all_pairs<0, kSpheres, kSlots>(a, pairs, n); break;
    case 1: all_pairs<1, kSpheres, kSlots>(a, pairs, n); break;
    default: all_pairs<2, kSpheres, kSlots>(a, pairs, n); break;
  }
}

void run_pairs(const Arrays& a, const int* pairs, int n) {
  const bool slots = a.f && a.slot_side;
  if (a.spheres) {
    slots ? pairs_with_lever<true, true>(a, pairs, n) : pairs_with_lever<true, false>(a, pairs, n);
  } else {
    slots ? pairs_with_lever<false, true>(a, pairs, n) : pairs_with_lever<false, false>(a, pairs, n);
  }
}

void run_walls(const Arrays& a, const WallContact* c, double* out, int n) {
  if (a.lever == 0) {
    all_walls<0>(a, c, out, n);
  } else {
    all_walls<1>(a, c, out, n);  // R* = r against a wall: both other arms are r
  }
}
