#pragma once
// The revised NIOSH lifting equation (Waters T.R., Putz-Anderson V., Garg A., Fine L.J. (1993),
// Ergonomics 36(7):749-776; Applications Manual for the Revised NIOSH Lifting Equation, DHHS
// (NIOSH) 94-110, 1994), metric form:
//
//   RWL = LC x HM x VM x DM x AM x FM x CM        LI = load / RWL
//   LC  = 23 kg (load constant)
//   HM  = 25 / H       H horizontal distance of the hands from the mid-point between the ankles,
//                      cm; H < 25 -> 1; H > 63 -> 0
//   VM  = 1 - 0.003 |V - 75|   V vertical height of the hands above the floor, cm; V > 175 -> 0
//   DM  = 0.82 + 4.5 / D       D vertical travel distance, cm; D < 25 -> 1; D > 175 -> 0
//   AM  = 1 - 0.0032 A         A asymmetry angle, degrees; A > 135 -> 0
//   FM  frequency multiplier, Table 5 of the manual (lifts / min x work duration x V < or >= 75)
//   CM  coupling multiplier, Table 7 (good 1.00; fair 0.95 when V < 75 else 1.00; poor 0.90)
//   (REBA's "unacceptable" coupling, which NIOSH does not have, is scored as poor.)
// A frequency between two tabulated ones takes the row of the next higher tabulated frequency
// (the more protective multiplier); frequencies up to 0.2 / min use the 0.2 row; above 15 / min
// FM = 0.

#include <algorithm>
#include <array>
#include <cmath>

#include "mbk/core/error.hpp"
#include "mbk/workload/reba.hpp"  // coupling

namespace mbk::workload {

enum class lift_duration { short_duration, moderate_duration, long_duration };  ///< <= 1 h, 1-2 h, 2-8 h

struct lift_task {
  double horizontal_cm = 25.0;  ///< H at the origin (or destination) of the lift
  double vertical_cm = 75.0;    ///< V at the same point
  double travel_cm = 25.0;      ///< D, |V_origin - V_destination|
  double asymmetry_deg = 0.0;   ///< A
  double frequency_per_min = 0.2;
  lift_duration duration = lift_duration::short_duration;
  workload::coupling coupling = workload::coupling::good;
};

struct lift_result {
  double hm = 0, vm = 0, dm = 0, am = 0, fm = 0, cm = 0;
  double rwl_kg = 0;  ///< recommended weight limit
  double li = 0;      ///< lifting index load / RWL (inf when RWL is 0 and the load positive)
};

namespace niosh_tables {
inline constexpr std::array<double, 18> frequencies{0.2, 0.5, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 1e300};
// fm[row][2 duration + (V >= 75)]; the last row (> 15 / min) is all zero.
inline constexpr std::array<std::array<double, 6>, 18> fm{{
    {1.00, 1.00, 0.95, 0.95, 0.85, 0.85},
    {0.97, 0.97, 0.92, 0.92, 0.81, 0.81},
    {0.94, 0.94, 0.88, 0.88, 0.75, 0.75},
    {0.91, 0.91, 0.84, 0.84, 0.65, 0.65},
    {0.88, 0.88, 0.79, 0.79, 0.55, 0.55},
    {0.84, 0.84, 0.72, 0.72, 0.45, 0.45},
    {0.80, 0.80, 0.60, 0.60, 0.35, 0.35},
    {0.75, 0.75, 0.50, 0.50, 0.27, 0.27},
    {0.70, 0.70, 0.42, 0.42, 0.22, 0.22},
    {0.60, 0.60, 0.35, 0.35, 0.18, 0.18},
    {0.52, 0.52, 0.30, 0.30, 0.00, 0.15},
    {0.45, 0.45, 0.26, 0.26, 0.00, 0.13},
    {0.41, 0.41, 0.00, 0.23, 0.00, 0.00},
    {0.37, 0.37, 0.00, 0.21, 0.00, 0.00},
    {0.00, 0.34, 0.00, 0.00, 0.00, 0.00},
    {0.00, 0.31, 0.00, 0.00, 0.00, 0.00},
    {0.00, 0.28, 0.00, 0.00, 0.00, 0.00},
    {0.00, 0.00, 0.00, 0.00, 0.00, 0.00},
}};
}  // namespace niosh_tables

[[nodiscard]] inline double niosh_frequency_multiplier(double lifts_per_min, lift_duration d, double vertical_cm) {
  MBK_EXPECTS(std::isfinite(lifts_per_min) && lifts_per_min >= 0.0, "lift frequency", lifts_per_min,
              "expected lifts per minute >= 0");
  std::size_t row = 0;
  while (niosh_tables::frequencies[row] < lifts_per_min) ++row;  // first tabulated frequency >= F
  const std::size_t col = 2 * static_cast<std::size_t>(d) + (vertical_cm >= 75.0 ? 1 : 0);
  return niosh_tables::fm[row][col];
}

[[nodiscard]] inline double niosh_coupling_multiplier(workload::coupling c, double vertical_cm) {
  switch (c) {
    case workload::coupling::good: return 1.00;
    case workload::coupling::fair: return vertical_cm < 75.0 ? 0.95 : 1.00;
    case workload::coupling::poor:
    case workload::coupling::unacceptable: return 0.90;
  }
  return 0.90;
}

/// RWL and the lifting index of `load_kg` for one lift.
[[nodiscard]] inline lift_result niosh_lifting_equation(const lift_task& t, double load_kg) {
  for (const double v : {t.horizontal_cm, t.vertical_cm, t.travel_cm, t.asymmetry_deg})
    MBK_EXPECTS(std::isfinite(v) && v >= 0.0, "lift geometry", v, "expected finite, non-negative distances and angles");
  MBK_EXPECTS(std::isfinite(load_kg) && load_kg >= 0.0, "lifted load", load_kg, "expected a mass >= 0 kg");
  lift_result r;
  r.hm = t.horizontal_cm > 63.0 ? 0.0 : 25.0 / std::max(t.horizontal_cm, 25.0);
  r.vm = t.vertical_cm > 175.0 ? 0.0 : 1.0 - 0.003 * std::abs(t.vertical_cm - 75.0);
  r.dm = t.travel_cm > 175.0 ? 0.0 : 0.82 + 4.5 / std::max(t.travel_cm, 25.0);
  r.am = t.asymmetry_deg > 135.0 ? 0.0 : 1.0 - 0.0032 * t.asymmetry_deg;
  r.fm = niosh_frequency_multiplier(t.frequency_per_min, t.duration, t.vertical_cm);
  r.cm = niosh_coupling_multiplier(t.coupling, t.vertical_cm);
  constexpr double load_constant_kg = 23.0;
  r.rwl_kg = load_constant_kg * r.hm * r.vm * r.dm * r.am * r.fm * r.cm;
  r.li = r.rwl_kg > 0.0 ? load_kg / r.rwl_kg : (load_kg > 0.0 ? HUGE_VAL : 0.0);
  return r;
}

}  // namespace mbk::workload
