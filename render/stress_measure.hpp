#pragma once
// Per-particle colour measures. The particle's stress tensor is its contact
// sum f (x) l (N m, row-major, entry 3i+j = sum f_i l_j) over its volume
// 4/3 pi r^3; pressure is positive in compression (f points against l).
#include <cmath>
#include <string>

#include "host/errors.hpp"

namespace mixstress::render {

enum class Measure { sqrt_j2, von_mises, pressure, speed };

inline Measure parse_measure(const std::string& s) {
  if (s == "sqrt_j2") return Measure::sqrt_j2;
  if (s == "von_mises") return Measure::von_mises;
  if (s == "pressure") return Measure::pressure;
  if (s == "speed") return Measure::speed;
  throw InputError("unknown colour measure '" + s + "' (choose sqrt_j2, von_mises, pressure or speed)");
}
inline std::string measure_name(Measure m) {
  switch (m) {
    case Measure::sqrt_j2:
      return "sqrt_j2";
    case Measure::von_mises:
      return "von_mises";
    case Measure::pressure:
      return "pressure";
    default:
      return "speed";
  }
}
// Scalar-bar title, with the unit.
inline std::string measure_label(Measure m) {
  switch (m) {
    case Measure::sqrt_j2:
      return "sqrt(J2) [Pa]";
    case Measure::von_mises:
      return "von Mises [Pa]";
    case Measure::pressure:
      return "pressure [Pa]";
    default:
      return "speed [m/s]";
  }
}

// stress_Nm: 9 entries; velocity_m_s: 3 entries (used by speed only).
inline double particle_measure(Measure m, const double* stress_Nm, double radius_m, const double* velocity_m_s) {
  if (m == Measure::speed)
    return std::sqrt(velocity_m_s[0] * velocity_m_s[0] + velocity_m_s[1] * velocity_m_s[1] + velocity_m_s[2] * velocity_m_s[2]);
  const double volume_m3 = 4.0 / 3.0 * M_PI * radius_m * radius_m * radius_m;
  double s[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s[3 * i + j] = 0.5 * (stress_Nm[3 * i + j] + stress_Nm[3 * j + i]) / volume_m3;
  const double pressure_Pa = -(s[0] + s[4] + s[8]) / 3;
  if (m == Measure::pressure) return pressure_Pa;
  double dd = 0;  // deviator : deviator
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = s[3 * i + j] + (i == j ? pressure_Pa : 0);
      dd += d * d;
    }
  const double j2 = 0.5 * dd;
  return m == Measure::von_mises ? std::sqrt(3 * j2) : std::sqrt(j2);
}

}  // namespace mixstress::render
