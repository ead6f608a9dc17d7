// The body of the four-lane pair law (lanes.h), included by lanes_base.cpp and lanes_avx2.cpp
// inside an unnamed namespace, after <immintrin.h> and lanes.h. Each line follows the scalar
// line of World::pair_forces or of a kernel in this folder that it reproduces; the comments
// name them.

#pragma GCC diagnostic ignored "-Wpsabi"  // the lane functions are always inlined: no call passes a vector
typedef double D4 __attribute__((vector_size(32)));
typedef decltype(D4{} > D4{}) M4;  // a lane mask: all ones or zero

[[gnu::always_inline]] inline D4 splat(double s) { return D4{s, s, s, s}; }

[[gnu::always_inline]] inline D4 sqrt4(D4 a) {
#if defined(__AVX__)
  return reinterpret_cast<D4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
#else
  typedef double D2 __attribute__((vector_size(16)));
  const D2 lo = reinterpret_cast<D2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(D2{a[0], a[1]})));
  const D2 hi = reinterpret_cast<D2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(D2{a[2], a[3]})));
  return D4{lo[0], lo[1], hi[0], hi[1]};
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
[[gnu::always_inline]] inline V3 gather3(const double* a, const int* idx) {
  return {gather(a, idx, 3, 0), gather(a, idx, 3, 1), gather(a, idx, 3, 2)};
}
[[gnu::always_inline]] inline void scatter3(double* a, const int* idx, int stride, int off, const V3& v) {
  for (int l = 0; l < 4; ++l) {
    double* q = a + static_cast<long>(idx[l]) * stride + off;
    q[0] = v.x[l];
    q[1] = v.y[l];
    q[2] = v.z[l];
  }
}

template <int kLever>
[[gnu::always_inline]] inline void four_pairs(const demcal::dem::lanes::Arrays& A, const int* P) {
  int I[4], J[4], BI[4], BJ[4];
  const demcal::dem::lanes::LawConstants* L[4];
  for (int l = 0; l < 4; ++l) {
    I[l] = A.pair_ij[2 * P[l]];
    J[l] = A.pair_ij[2 * P[l] + 1];
    BI[l] = A.sub_body[I[l]];
    BJ[l] = A.sub_body[J[l]];
    L[l] = &A.law[A.species[BI[l]] * A.n_species + A.species[BJ[l]]];
  }
  auto constant = [&](double demcal::dem::lanes::LawConstants::*k) {
    return D4{L[0]->*k, L[1]->*k, L[2]->*k, L[3]->*k};
  };
  const D4 zero = splat(0.0);

  // Geometry (World::pair_forces).
  const V3 xi = gather3(A.sub_x, I), xj = gather3(A.sub_x, J);
  const D4 r_i = gather(A.sub_r, I, 1, 0), r_j = gather(A.sub_r, J, 1, 0);
  const V3 d = xi - xj;
  const D4 reach = r_i + r_j;
  const D4 dist = sqrt4(dot(d, d));
  const V3 n = (splat(1.0) / dist) * d;  // d * (1 / dist)
  const D4 delta = reach - dist;
  const D4 R_star = gather(A.pair_star, P, 2, 0), m_star = gather(A.pair_star, P, 2, 1);
  const D4 r_less = r_i - splat(0.5) * delta;  // r_i − δ/2
  const V3 c = xi - r_less * n;                // contact point
  const V3 arm_i = c - gather3(A.x, BI), arm_j = c - gather3(A.x, BJ);
  const V3 w_i = gather3(A.w, BI), w_j = gather3(A.w, BJ);
  const V3 v_rel = (gather3(A.v, BI) + cross(w_i, arm_i)) - (gather3(A.v, BJ) + cross(w_j, arm_j));
  D4 lever_i, lever_j;
  if constexpr (kLever == 0) {  // lever_to_centre: r − δ/2 for a sphere, |arm| for a clump
    const M4 sphere_i = M4{A.single_sphere[BI[0]], A.single_sphere[BI[1]], A.single_sphere[BI[2]],
                           A.single_sphere[BI[3]]} != 0;
    const M4 sphere_j = M4{A.single_sphere[BJ[0]], A.single_sphere[BJ[1]], A.single_sphere[BJ[2]],
                           A.single_sphere[BJ[3]]} != 0;
    const D4 r_less_j = r_j - splat(0.5) * delta;
    lever_i = r_less;
    lever_j = r_less_j;
    if (!(sphere_i[0] && sphere_i[1] && sphere_i[2] && sphere_i[3])) {
      lever_i = pick(sphere_i, r_less, sqrt4(dot(arm_i, arm_i)));
    }
    if (!(sphere_j[0] && sphere_j[1] && sphere_j[2] && sphere_j[3])) {
      lever_j = pick(sphere_j, r_less_j, sqrt4(dot(arm_j, arm_j)));
    }
  } else if constexpr (kLever == 1) {
    lever_i = r_i;
    lever_j = r_j;
  } else {
    lever_i = lever_j = R_star;
  }
  const D4 inv_I_i = gather(A.inv_I_min, BI, 1, 0), inv_I_j = gather(A.inv_I_min, BJ, 1, 0);

  // Hertz (normal_hertz.h), with the root Mindlin shares.
  const D4 root = sqrt4(R_star * delta);
  const D4 S_n = (splat(2.0) * constant(&demcal::dem::lanes::LawConstants::E_star)) * root;
  const D4 F_el = (S_n * delta) * splat(2.0 / 3.0);
  // EDEM normal damping (damping_edem.h, model.h).
  const D4 v_n = dot(v_rel, n);
  const D4 beta_k = splat(1.8257418583505538) * constant(&demcal::dem::lanes::LawConstants::beta);
  const D4 gamma_n = beta_k * sqrt4(S_n * m_star);
  const D4 F_n = F_el - gamma_n * v_n;

  // Mindlin (tangential_mindlin.h).
  const D4 S_t = (splat(8.0) * constant(&demcal::dem::lanes::LawConstants::G_star)) * root;
  const V3 v_t = v_rel - v_n * n;
  V3 dt_spring = {gather(A.hist, P, 6, 0), gather(A.hist, P, 6, 1), gather(A.hist, P, 6, 2)};
  const D4 len0 = sqrt4(dot(dt_spring, dt_spring));
  {
    const V3 turned = dt_spring - dot(dt_spring, n) * n;
    const D4 len1 = sqrt4(dot(turned, turned));
    const D4 scale = pick(len1 > zero, len0 / len1, zero);
    dt_spring = pick(len0 > zero, scale * turned, dt_spring);
  }
  const D4 dt = splat(A.dt);
  dt_spring = dt_spring + dt * v_t;
  const D4 gamma_t = beta_k * sqrt4(S_t * m_star);
  const V3 F_damp = (-gamma_t) * v_t;
  V3 F_t = (-S_t) * dt_spring + F_damp;
  const D4 F_max = constant(&demcal::dem::lanes::LawConstants::mu_s) * F_el;
  const D4 F_mag = sqrt4(dot(F_t, F_t));
  const M4 slides = F_mag > F_max;
  if (slides[0] || slides[1] || slides[2] || slides[3]) {
    const V3 F_capped = (F_max / F_mag) * F_t;
    const V3 reset = pick(S_t > zero, (splat(1.0) / S_t) * (F_damp - F_capped), V3{zero, zero, zero});
    F_t = pick(slides, F_capped, F_t);
    dt_spring = pick(slides, reset, dt_spring);
  }

  // cdt rolling resistance (rolling_cdt.h); zero where it is off.
  V3 roll_i{zero, zero, zero}, roll_j{zero, zero, zero};
  const M4 rolling = constant(&demcal::dem::lanes::LawConstants::rolling) > zero;
  if (rolling[0] || rolling[1] || rolling[2] || rolling[3]) {
    const V3 w_rel = w_i - w_j;
    const V3 w_roll = w_rel - dot(w_rel, n) * n;
    const D4 w_mag = sqrt4(dot(w_roll, w_roll));
    const D4 rate = dt * (lever_i * inv_I_i + lever_j * inv_I_j);
    D4 M = constant(&demcal::dem::lanes::LawConstants::mu_r) * F_el;
    const D4 limit = w_mag / rate;
    M = pick(rate > zero, pick(limit < M, limit, M), M);  // std::min(M, limit)
    const V3 w_hat = (splat(1.0) / w_mag) * w_roll;
    const M4 on = rolling & ~(w_mag <= zero);
    roll_i = pick(on, ((-M) * lever_i) * w_hat, roll_i);
    roll_j = pick(on, (M * lever_j) * w_hat, roll_j);
  }

  // The contact's result (model.h) and the torques about the centres (World::pair_forces).
  const V3 force = F_n * n + F_t;
  const V3 torque_i = cross(arm_i, force) + roll_i;
  const V3 torque_j = cross(arm_j, -force) + roll_j;
  scatter3(A.hist, P, 6, 0, dt_spring);
  scatter3(A.result, P, 9, 0, force);
  scatter3(A.result, P, 9, 3, torque_i);
  scatter3(A.result, P, 9, 6, torque_j);
}

template <int kLever>
void all_pairs(const demcal::dem::lanes::Arrays& a, const int* pairs, int n) {
  for (int k = 0; k < n; k += 4) four_pairs<kLever>(a, pairs + k);
}

void run_lanes(const demcal::dem::lanes::Arrays& a, const int* pairs, int n) {
  switch (a.lever) {
    case 0: all_pairs<0>(a, pairs, n); break;
    case 1: all_pairs<1>(a, pairs, n); break;
    default: all_pairs<2>(a, pairs, n); break;
  }
}
