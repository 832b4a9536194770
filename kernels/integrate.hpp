#pragma once
// Velocity Verlet for spheres: half kick with the forces of the current step,
// drift, new forces (which see the half-step velocity, as in LIGGGHTS), half
// kick (the closing kick is fused into the force pass, finish_pass.hpp). Gravity enters the kick as an acceleration. Oriented shapes will
// replace the rotational part of the kick with a quaternion update; the
// translational part is shared.
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "parallel.hpp"
#include "particle_store.hpp"
#include "simd.hpp"

namespace mixstress {

// Half kick of particle i with the force and torque given (the finish pass
// passes the sums it holds in registers).
template <class T>
MIXSTRESS_INLINE void kick_one(const ParticleView<T>& p, std::int64_t i, T half_dt, Vec3<T> gravity, Vec3<T> force, Vec3<T> torque) {
  store_vec(p.velocity, i, load_vec(p.velocity, i) + half_dt * (p.inv_mass[i] * force + gravity));
  store_vec(p.angular_velocity, i, load_vec(p.angular_velocity, i) + (half_dt * p.inv_inertia[i]) * torque);
}

struct DriftStatus {
  std::int64_t bad_slot = -1;  // smallest slot that left the box or is not finite, or -1
  double max_speed2 = 0;       // m^2/s^2, largest |v|^2 of the drift: times dt, it bounds every displacement of the step
};

// Opening half kick and drift of a step, with the checks every step needs
// folded into the same pass. The checks are reductions (a count and a
// largest speed) rather than "first bad index", so the loop vectorises; the
// offending slot is looked for only when there is one. NaN fails every
// comparison, hence the negated form of the box test. The lists' rebuild
// tests use the largest speed (the host sums it times dt since each
// build): reading the positions of the last build for a displacement, 24
// bytes per particle per step, made this pass 10 % slower.
struct DriftSums {
  std::int64_t outside = 0;  // coordinates outside the box (or NaN)
  double speed2 = 0;         // m^2/s^2, largest |v|^2
};

template <class T>
DriftSums kick_drift_range(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T dt, Vec3<T> gravity, Vec3<T> lo, Vec3<T> hi) {
  const T h = T(0.5) * dt;
  std::int64_t outside = 0;
  T speed2 = 0;
  // Clang 14 cannot vectorise a floating max without -ffinite-math-only (it
  // would say so at every build); its scalar loop is as fast here as GCC's
  // vectorised one (float: 55 and 58 us per step).
#ifndef __clang__
#pragma omp simd reduction(+ : outside) reduction(max : speed2)
#endif
  for (std::int64_t i = first; i < last; ++i) {
    kick_one(p, i, h, gravity, load_vec(p.force, i), load_vec(p.torque, i));
    const Vec3<T> v = load_vec(p.velocity, i);
    const Vec3<T> x = load_vec(p.position, i) + dt * v;
    store_vec(p.position, i, x);
    const T s2 = norm2(v);
    speed2 = s2 > speed2 ? s2 : speed2;
    const bool ok = x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
    outside += ok ? 0 : 1;
  }
  return {outside, double(speed2)};
}

#ifdef MIXSTRESS_AVX512
// GCC 12 warns about the deliberately undefined source register inside its
// own permute and reduce intrinsics (a false positive).
#pragma GCC diagnostic push
#ifndef __clang__
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"
// Groups of 8 particles in AVX-512 (double): their Vec3s are 24
// consecutive doubles, i.e. three registers, and a per-particle scalar
// (1/m, 1/I) is spread over them with one permutation each. The compiler's
// vectorisation of the AoS loops permutes every field into x, y, z
// registers and back instead, ~3x slower (docs/performance.md).
struct GroupMasks {
  __mmask8 particles;  // the group's particles (8 but in a last, partial group)
  __mmask8 reg[3];     // their doubles in each of the three registers
};
inline GroupMasks group_masks(std::int64_t m) {
  GroupMasks k;
  k.particles = static_cast<__mmask8>((1u << m) - 1u);
  for (int r = 0; r < 3; ++r) {
    const std::int64_t d = 3 * m - 8 * r;
    k.reg[r] = static_cast<__mmask8>(d >= 8 ? 0xFFu : d <= 0 ? 0u : (1u << d) - 1u);
  }
  return k;
}
// a.x a.y a.z repeated, as register r of the three.
inline __m512d vec3_pattern(Vec3<double> a, int r) {
  const double c[3] = {a.x, a.y, a.z};
  const int o = (8 * r) % 3;
  return _mm512_setr_pd(c[o % 3], c[(o + 1) % 3], c[(o + 2) % 3], c[o % 3], c[(o + 1) % 3], c[(o + 2) % 3], c[o % 3], c[(o + 1) % 3]);
}

// kick_one for a group: V, W, F, Tq point at the group's first Vec3, IM, II
// at its first particle; the new velocities are also left in v. The same
// operations as kick_one (the same bits, test_integrate).
struct GroupKick {
  __m512i spread[3];  // particle of each double, per register
  __m512d gravity[3], half_dt;
  GroupKick(double h, Vec3<double> g)
      : spread{_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2), _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
               _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7)},
        gravity{vec3_pattern(g, 0), vec3_pattern(g, 1), vec3_pattern(g, 2)},
        half_dt(_mm512_set1_pd(h)) {}
  // Kicks = 2: the closing half kick of a step and the opening one of the
  // next with the same forces, in registers (the same bits as two calls).
  template <int Kicks = 1>
  MIXSTRESS_INLINE void apply(const GroupMasks& k, double* V, double* W, const double* F, const double* Tq, const double* IM,
                              const double* II, __m512d v[3]) const {
    const __m512d im = _mm512_maskz_loadu_pd(k.particles, IM);
    const __m512d hii = _mm512_mul_pd(half_dt, _mm512_maskz_loadu_pd(k.particles, II));
    for (int r = 0; r < 3; ++r) {
      const __m512d a = _mm512_fmadd_pd(_mm512_permutexvar_pd(spread[r], im), _mm512_maskz_loadu_pd(k.reg[r], F + 8 * r), gravity[r]);
      const __m512d hii_r = _mm512_permutexvar_pd(spread[r], hii), tq = _mm512_maskz_loadu_pd(k.reg[r], Tq + 8 * r);
      v[r] = _mm512_maskz_loadu_pd(k.reg[r], V + 8 * r);
      __m512d w = _mm512_maskz_loadu_pd(k.reg[r], W + 8 * r);
      for (int kick = 0; kick < Kicks; ++kick) {
        v[r] = _mm512_fmadd_pd(half_dt, a, v[r]);
        w = _mm512_fmadd_pd(hii_r, tq, w);
      }
      _mm512_mask_storeu_pd(V + 8 * r, k.reg[r], v[r]);
      _mm512_mask_storeu_pd(W + 8 * r, k.reg[r], w);
    }
  }
};
static_assert(sizeof(Vec3<double>) == 3 * sizeof(double));

// The loop above in groups of 8 (double, AVX-512). The arithmetic is the loop's,
// operation for operation (the same bits, test_integrate), except the order
// of the three squares in |v|^2, which the compiler picks for the loop (and
// not the same in its vector body and its remainder). A last partial group
// is masked, so every particle goes through the same instructions, whatever
// the thread count.
// Kicks = 2: the step's closing half kick first (closing_kick_drift_range).
template <int Kicks>
DriftSums kick_drift_groups(const ParticleView<double>& p, std::int64_t first, std::int64_t last, double dt, Vec3<double> g,
                            Vec3<double> lo, Vec3<double> hi) {
  double* X = &p.position[0].x;
  double* V = &p.velocity[0].x;
  double* W = &p.angular_velocity[0].x;
  const double* F = &p.force[0].x;
  const double* Tq = &p.torque[0].x;
  // The x, y, z of 8 particles picked out of three registers.
  const __m512i ix01 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), ix2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i iy01 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), iy2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i iz01 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), iz2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  const GroupKick kick(0.5 * dt, g);
  const __m512d L[3] = {vec3_pattern(lo, 0), vec3_pattern(lo, 1), vec3_pattern(lo, 2)};
  const __m512d U[3] = {vec3_pattern(hi, 0), vec3_pattern(hi, 1), vec3_pattern(hi, 2)};
  const __m512d DT = _mm512_set1_pd(dt);
  auto pick = [](__m512d a, __m512d b, __m512d c, __m512i i01, __m512i i2) {
    return _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, i01, b), i2, c);
  };
  __m512d speed_max = _mm512_setzero_pd();
  std::int64_t outside = 0;
  for (std::int64_t i = first; i < last; i += 8) {
    const GroupMasks k = group_masks(last - i < 8 ? last - i : 8);
    const std::int64_t base = 3 * i;
    __m512d v[3], x[3];
    kick.apply<Kicks>(k, V + base, W + base, F + base, Tq + base, p.inv_mass + i, p.inv_inertia + i, v);
    for (int r = 0; r < 3; ++r) {
      const std::int64_t o = base + 8 * r;
      x[r] = _mm512_fmadd_pd(DT, v[r], _mm512_maskz_loadu_pd(k.reg[r], X + o));
      _mm512_mask_storeu_pd(X + o, k.reg[r], x[r]);
      const __mmask8 ok = _mm512_cmp_pd_mask(x[r], L[r], _CMP_GE_OQ) & _mm512_cmp_pd_mask(x[r], U[r], _CMP_LE_OQ);
      outside += __builtin_popcount(static_cast<unsigned>(k.reg[r] & ~ok));
    }
    const __m512d vx = pick(v[0], v[1], v[2], ix01, ix2), vy = pick(v[0], v[1], v[2], iy01, iy2), vz = pick(v[0], v[1], v[2], iz01, iz2);
    speed_max = _mm512_max_pd(speed_max, _mm512_fmadd_pd(vz, vz, _mm512_fmadd_pd(vy, vy, _mm512_mul_pd(vx, vx))));
  }
  return {outside, _mm512_reduce_max_pd(speed_max)};
}

inline DriftSums kick_drift_range(const ParticleView<double>& p, std::int64_t first, std::int64_t last, double dt, Vec3<double> g,
                                  Vec3<double> lo, Vec3<double> hi) {
  return kick_drift_groups<1>(p, first, last, dt, g, lo, hi);
}
inline DriftSums closing_kick_drift_range(const ParticleView<double>& p, std::int64_t first, std::int64_t last, double dt, Vec3<double> g,
                                          Vec3<double> lo, Vec3<double> hi) {
  return kick_drift_groups<2>(p, first, last, dt, g, lo, hi);
}
#pragma GCC diagnostic pop
#endif

// The closing half kick of the particles [first, last), whose force and
// torque are complete.
template <class T>
MIXSTRESS_INLINE void closing_kick(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T h, Vec3<T> gravity) {
#ifdef MIXSTRESS_AVX512
  if constexpr (std::is_same_v<T, double>) {
    const GroupKick kick(h, gravity);
    for (std::int64_t i = first; i < last; i += 8) {
      const GroupMasks k = group_masks(last - i < 8 ? last - i : 8);
      __m512d v[3];
      kick.apply(k, &p.velocity[i].x, &p.angular_velocity[i].x, &p.force[i].x, &p.torque[i].x, p.inv_mass + i, p.inv_inertia + i, v);
    }
    return;
  }
#endif
  for (std::int64_t i = first; i < last; ++i) kick_one(p, i, h, gravity, p.force[i], p.torque[i]);
}

// The closing half kick of a step, then the next step's opening kick and
// drift (the finish pass's FinishEnd::kick_drift): with AVX-512 (double)
// one pass over the groups, the velocities kicked twice in registers
// (the overload above).
template <class T>
DriftSums closing_kick_drift_range(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T dt, Vec3<T> gravity, Vec3<T> lo,
                                   Vec3<T> hi) {
  closing_kick(p, first, last, T(0.5) * dt, gravity);
  return kick_drift_range(p, first, last, dt, gravity, lo, hi);
}

// The status of a drift from its sums: the offending slot is looked for
// only when a coordinate was outside the box (or NaN).
template <class T>
DriftStatus drift_status(const ParticleStore<T>& store, DriftSums sums, Vec3<T> lo, Vec3<T> hi) {
  DriftStatus status;
  status.max_speed2 = sums.speed2;
  if (sums.outside > 0)
    for (std::size_t i = 0; i < store.size(); ++i) {
      const Vec3<T> x = store.position[i];
      if (!(x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z)) {
        status.bad_slot = static_cast<std::int64_t>(i);
        break;
      }
    }
  return status;
}

}  // namespace mixstress
