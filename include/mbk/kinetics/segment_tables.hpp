#pragma once
// Published body-segment inertial parameter (BSIP) tables, as data: each row gives, for one
// segment, its mass as a fraction of body mass, the position of its centre of mass along the
// segment (fraction of the segment length from the proximal endpoint) and its radii of gyration
// about the centre of mass (fractions of the segment length) about three anatomical axes:
//   sagittal      the anteroposterior axis (rotation in the frontal plane)
//   transverse    the mediolateral axis (rotation in the sagittal plane: flexion / extension)
//   longitudinal  the segment's long axis, proximal -> distal endpoint
//
// Sources (values transcribed from the papers' tables; the tests check their published sums):
//  - de Leva P. (1996), Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters,
//    J. Biomech. 29(9):1223-1230, Table 4 (young adults; 100 women, 15 men measured by gamma-ray
//    scanning, endpoints moved to joint centres). Endpoints: VERT vertex, CERV C7 cervicale,
//    XYPH xiphoid, OMPH omphalion, MIDH mid-point of the hip joint centres, SJC/EJC/WJC shoulder,
//    elbow, wrist joint centres, MET3 third metacarpale, HJC/KJC hip and knee joint centres,
//    LMAL lateral malleolus, HEEL heel, TTIP tip of the longest toe. The whole-body mass fractions
//    sum to 100.00 % (male) and 99.99 % (female, as published); the upper, middle and lower trunk
//    sum to the trunk.
//  - Dempster W.T. (1955), Space requirements of the seated operator, WADC-TR-55-159, as tabulated
//    by Winter D.A. (2009), Biomechanics and Motor Control of Human Movement, 4th ed., Table 4.1
//    (8 male cadavers; one radius of gyration about the centre of mass, used here for both
//    transverse axes; no longitudinal radius is published: it is NaN, see segment_parameters.hpp).

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

namespace mbk::kinetics {

enum class sex { female, male };

/// One segment's row of a BSIP table (fractions, dimensionless).
struct segment_fractions {
  std::string_view segment;   ///< "thigh", "upper_trunk", ...
  std::string_view proximal;  ///< proximal endpoint landmark
  std::string_view distal;    ///< distal endpoint landmark
  double mass;                ///< segment mass / body mass
  double com;                 ///< centre of mass distance from `proximal` / segment length
  double r_sagittal;          ///< radius of gyration about the anteroposterior axis / length
  double r_transverse;        ///< radius of gyration about the mediolateral axis / length
  double r_longitudinal;      ///< radius of gyration about the long axis / length (NaN: unpublished)
};

/// A named table and the segments it covers.
struct segment_table {
  std::string_view name;
  std::span<const segment_fractions> rows;

  [[nodiscard]] std::optional<segment_fractions> find(std::string_view segment) const {
    for (const auto& r : rows)
      if (r.segment == segment) return r;
    return std::nullopt;
  }
};

namespace detail {
inline constexpr double unpublished = std::numeric_limits<double>::quiet_NaN();

// de Leva (1996) Table 4, percentages divided by 100 below.
inline constexpr std::array<segment_fractions, 11> de_leva_male{{
    {"head", "VERT", "CERV", 6.94, 59.76, 36.2, 37.6, 31.2},
    {"trunk", "CERV", "MIDH", 43.46, 44.86, 37.2, 34.7, 19.1},
    {"upper_trunk", "CERV", "XYPH", 15.96, 29.99, 71.6, 45.4, 65.9},
    {"middle_trunk", "XYPH", "OMPH", 16.33, 45.02, 48.2, 38.3, 46.8},
    {"lower_trunk", "OMPH", "MIDH", 11.17, 61.15, 61.5, 55.1, 58.7},
    {"upper_arm", "SJC", "EJC", 2.71, 57.72, 28.5, 26.9, 15.8},
    {"forearm", "EJC", "WJC", 1.62, 45.74, 27.6, 26.5, 12.1},
    {"hand", "WJC", "MET3", 0.61, 79.00, 62.8, 51.3, 40.1},
    {"thigh", "HJC", "KJC", 14.16, 40.95, 32.9, 32.9, 14.9},
    {"shank", "KJC", "LMAL", 4.33, 44.59, 25.5, 24.9, 10.3},
    {"foot", "HEEL", "TTIP", 1.37, 44.15, 25.7, 24.5, 12.4},
}};
inline constexpr std::array<segment_fractions, 11> de_leva_female{{
    {"head", "VERT", "CERV", 6.68, 58.94, 33.0, 35.9, 31.8},
    {"trunk", "CERV", "MIDH", 42.57, 41.51, 35.7, 33.9, 17.1},
    {"upper_trunk", "CERV", "XYPH", 15.45, 20.77, 74.6, 50.2, 71.8},
    {"middle_trunk", "XYPH", "OMPH", 14.65, 45.12, 43.3, 35.4, 41.5},
    {"lower_trunk", "OMPH", "MIDH", 12.47, 49.20, 43.3, 40.2, 44.4},
    {"upper_arm", "SJC", "EJC", 2.55, 57.54, 27.8, 26.0, 14.8},
    {"forearm", "EJC", "WJC", 1.38, 45.59, 26.1, 25.7, 9.4},
    {"hand", "WJC", "MET3", 0.56, 74.74, 53.1, 45.4, 33.5},
    {"thigh", "HJC", "KJC", 14.78, 36.12, 36.9, 36.4, 16.2},
    {"shank", "KJC", "LMAL", 4.81, 44.16, 27.1, 26.7, 9.3},
    {"foot", "HEEL", "TTIP", 1.29, 40.14, 29.9, 27.9, 13.9},
}};

// Winter (2009) Table 4.1 (Dempster), already fractions. Endpoints as Winter names them.
inline constexpr std::array<segment_fractions, 15> dempster{{
    {"hand", "wrist axis", "knuckle II middle finger", 0.006, 0.506, 0.297, 0.297, unpublished},
    {"forearm", "elbow axis", "ulnar styloid", 0.016, 0.430, 0.303, 0.303, unpublished},
    {"upper_arm", "glenohumeral axis", "elbow axis", 0.028, 0.436, 0.322, 0.322, unpublished},
    {"forearm_and_hand", "elbow axis", "ulnar styloid", 0.022, 0.682, 0.468, 0.468, unpublished},
    {"total_arm", "glenohumeral joint", "ulnar styloid", 0.050, 0.530, 0.368, 0.368, unpublished},
    {"foot", "lateral malleolus", "head metatarsal II", 0.0145, 0.50, 0.475, 0.475, unpublished},
    {"shank", "femoral condyles", "medial malleolus", 0.0465, 0.433, 0.302, 0.302, unpublished},
    {"thigh", "greater trochanter", "femoral condyles", 0.100, 0.433, 0.323, 0.323, unpublished},
    {"foot_and_shank", "femoral condyles", "medial malleolus", 0.061, 0.606, 0.416, 0.416, unpublished},
    {"total_leg", "greater trochanter", "medial malleolus", 0.161, 0.447, 0.326, 0.326, unpublished},
    {"head_and_neck", "C7-T1 and 1st rib", "ear canal", 0.081, 1.000, 0.495, 0.495, unpublished},
    {"thorax", "C7-T1", "T12-L1 and diaphragm", 0.216, 0.82, unpublished, unpublished, unpublished},
    {"abdomen", "T12-L1", "L4-L5", 0.139, 0.44, unpublished, unpublished, unpublished},
    {"pelvis", "L4-L5", "greater trochanter", 0.142, 0.105, unpublished, unpublished, unpublished},
    {"trunk", "greater trochanter", "glenohumeral joint", 0.497, 0.50, unpublished, unpublished, unpublished},
}};

template <std::size_t N>
constexpr std::array<segment_fractions, N> from_percent(const std::array<segment_fractions, N>& t) {
  std::array<segment_fractions, N> out = t;
  for (auto& r : out) {
    r.mass /= 100.0;
    r.com /= 100.0;
    r.r_sagittal /= 100.0;
    r.r_transverse /= 100.0;
    r.r_longitudinal /= 100.0;
  }
  return out;
}
inline constexpr auto de_leva_male_fractions = from_percent(de_leva_male);
inline constexpr auto de_leva_female_fractions = from_percent(de_leva_female);
}  // namespace detail

/// de Leva (1996) Table 4 for one sex. The whole body is head + trunk + 2 x (upper arm, forearm,
/// hand, thigh, shank, foot); upper/middle/lower trunk are an alternative split of the trunk.
[[nodiscard]] inline segment_table de_leva_1996(sex s) {
  if (s == sex::male) return {"de Leva 1996 (male)", detail::de_leva_male_fractions};
  return {"de Leva 1996 (female)", detail::de_leva_female_fractions};
}

/// Dempster (1955) via Winter (2009) Table 4.1 (male cadavers). The whole body is head and neck +
/// trunk + 2 x (upper arm, forearm, hand, thigh, shank, foot); the trunk splits into thorax,
/// abdomen and pelvis.
[[nodiscard]] inline segment_table dempster_winter() { return {"Dempster 1955 (Winter 2009)", detail::dempster}; }

}  // namespace mbk::kinetics
