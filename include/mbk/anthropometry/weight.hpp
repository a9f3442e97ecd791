#pragma once
// Body weight from the volume of a body mesh (method.md section 7): weight = density x volume,
// then a correction for the fact that a heavier body is fatter and therefore less dense. Three
// models, named explicitly:
//
//  - density_only: w = rho V (rho = 985 kg/m^3 by default, the method's value), no correction.
//
//  - paper_eq5: the paper's Eq. 5 as written. w_ext = rho V, BMI_cal = w_ext / h^2 is placed in its
//    WHO category (underweight < 18.5, normal 18.5-24.9, overweight 25-29.9, obese >= 30) and
//        w = w_ext + (BMI_cal - BMI_median) h^2,
//    with BMI_median the middle of the category (bmi_category_median below). As written this
//    moves the weight away from the category's median, the opposite of what a lower density of
//    heavier bodies implies (method.md), so it is offered for comparison only.
//
//  - body_fat (the default): the density follows from the body-fat fraction, itself estimated
//    from BMI, age and sex, iterated to a fixed point:
//        BF%  = 1.20 BMI + 0.23 age - 10.8 s - 5.4           (Deurenberg, Weststrate & Seidell,
//               s = 1 for men, 0 for women, 1/2 unknown       Br J Nutr 65:105, 1991; adults)
//        D    = 495 / (BF% + 450)  g/cm^3                      (Siri 1961, two-compartment model)
//        w    = 1000 D (V - V_gas)
//        BMI  = w / h^2, repeated until w no longer changes.
//    D is the density of the tissue: hydrostatic weighing, where Siri's equation comes from,
//    subtracts the air in the lungs and gut. A body mesh encloses that air too, so V_gas is
//    removed from the mesh volume: the lung volume during quiet breathing, functional residual
//    capacity plus half a tidal volume (FRC from the ERS reference equations, Quanjer et al., Eur
//    Respir J 6 Suppl 16:5, 1993: men 2.34 h + 0.009 age - 1.09 L, women 2.24 h + 0.001 age -
//    1.00 L; tidal volume 0.5 L), plus 0.1 L of gastrointestinal gas (the usual allowance of
//    hydrodensitometry). The iteration contracts (|dw_(k+1)/dw_k| ~ 0.06 for an adult), so it
//    converges in a few steps. Unknown age: 30 years (reported as assumed).
//
// Which is closer, on the bodies of known mass mbk has (the procedural mean woman and man, built
// from ANSUR II's mean girths, whose mean masses are 67.8 kg and 85.5 kg;
// tests/anthropometry/test_body_measure.cpp): body_fat 1.4 % and 3.2 % off, paper_eq5 9.8 % and
// 4.4 %. Of the two corrections the method asks for, body_fat is the closer one on both bodies
// and the physically grounded one, so it is the default. The uncorrected density_only is 1.1 %
// and 1.8 % off on the same bodies, but that cannot rank it above body_fat: the two bodies' mass
// ratio is 1.261 while their volume ratio is 1.298: the procedural man is 3 % (equal densities,
// density_only) to 4 % (body_fat's densities: a leaner man, more lung air) too voluminous relative
// to the woman, an error of the body, not of the weight model. The bodies rank models 5 % apart
// (Eq. 5), not 2 %. Re-rank on scans of weighed people when the project has some.

#include <cmath>
#include <string_view>

#include "mbk/core/error.hpp"
#include "mbk/core/scalar.hpp"

namespace mbk::anthropometry {

enum class sex { unknown, female, male };

[[nodiscard]] inline std::string_view to_string(sex s) noexcept {
  return s == sex::female ? "f" : s == sex::male ? "m" : "unknown";
}

enum class bmi_category { underweight, normal, overweight, obese };

/// WHO adult BMI categories (kg/m^2): < 18.5, [18.5, 25), [25, 30), >= 30.
[[nodiscard]] inline bmi_category classify_bmi(double bmi) noexcept {
  return bmi < 18.5 ? bmi_category::underweight
         : bmi < 25.0 ? bmi_category::normal
         : bmi < 30.0 ? bmi_category::overweight
                      : bmi_category::obese;
}

[[nodiscard]] inline std::string_view to_string(bmi_category c) noexcept {
  switch (c) {
    case bmi_category::underweight: return "underweight";
    case bmi_category::normal: return "normal";
    case bmi_category::overweight: return "overweight";
    case bmi_category::obese: return "obese";
  }
  return "unknown";
}

/// The middle of a WHO category. The open-ended ones are closed at the WHO sub-category bounds
/// next to them: underweight from 16 (moderate thinness and above), obese up to 35 (class I).
[[nodiscard]] inline double bmi_category_median(bmi_category c) noexcept {
  switch (c) {
    case bmi_category::underweight: return (16.0 + 18.5) / 2;
    case bmi_category::normal: return (18.5 + 25.0) / 2;
    case bmi_category::overweight: return (25.0 + 30.0) / 2;
    case bmi_category::obese: return (30.0 + 35.0) / 2;
  }
  return missing();
}

enum class weight_model { density_only, paper_eq5, body_fat };

[[nodiscard]] inline std::string_view to_string(weight_model m) noexcept {
  return m == weight_model::density_only ? "density_only" : m == weight_model::paper_eq5 ? "paper_eq5" : "body_fat";
}

struct weight_options {
  weight_model model = weight_model::body_fat;
  double density_kg_m3 = 985.0;  ///< density_only and paper_eq5 (and body_fat's first guess)
  sex subject_sex = sex::unknown;
  double age_years = missing();  ///< NaN: unknown (body_fat assumes 30)
  /// Gas inside the mesh (lungs + gut), m^3; NaN: predicted as described above.
  double gas_volume_m3 = missing();
  /// The subject's stature (m) when known, for measure() (measure.hpp) to use in the BMI and the
  /// lung volume instead of the mesh's head-to-soles height, which a flexed pose shortens (a
  /// posed body's BMI then rises and body_fat's density with it: 4.8 % too light on one test
  /// pose). NaN: the measured height (right for a body in its rest pose or standing upright).
  double known_stature_m = missing();
  int max_iterations = 100;
  double tolerance_kg = 1e-9;
};

struct weight_estimate {
  weight_model model = weight_model::body_fat;
  double weight_kg = missing();
  double bmi = missing();              ///< of the estimated weight
  double stature_m = missing();        ///< the stature the BMI used
  double density_kg_m3 = missing();    ///< weight / mesh volume (the effective density)
  double body_fat_percent = missing(); ///< body_fat only
  double tissue_density_kg_m3 = missing();  ///< body_fat only: Siri's D
  double gas_volume_m3 = missing();    ///< body_fat only
  double age_years_used = missing();   ///< body_fat only
  int iterations = 0;
  bool converged = false;
};

/// Predicted lung volume during quiet breathing (FRC + half a 0.5 L tidal volume) plus 0.1 L of
/// gut gas, in m^3 (see the header comment). Unknown sex averages the two equations.
[[nodiscard]] inline double predicted_gas_volume_m3(double height_m, double age_years, sex s) {
  const double male = 2.34 * height_m + 0.009 * age_years - 1.09;
  const double female = 2.24 * height_m + 0.001 * age_years - 1.00;
  const double frc_l = s == sex::male ? male : s == sex::female ? female : 0.5 * (male + female);
  return (frc_l + 0.25 + 0.1) / 1000.0;
}

/// Body fat percentage from BMI, age and sex (Deurenberg 1991, adults).
[[nodiscard]] inline double deurenberg_body_fat_percent(double bmi, double age_years, sex s) {
  const double s_value = s == sex::male ? 1.0 : s == sex::female ? 0.0 : 0.5;
  return 1.20 * bmi + 0.23 * age_years - 10.8 * s_value - 5.4;
}

/// Body density (kg/m^3, gas excluded) of a body-fat percentage (Siri 1961).
[[nodiscard]] inline double siri_density_kg_m3(double body_fat_percent) { return 1000.0 * 495.0 / (body_fat_percent + 450.0); }

/// Weight of a body of mesh volume `volume_m3` and stature `height_m`.
[[nodiscard]] inline weight_estimate estimate_weight(double volume_m3, double height_m, const weight_options& opt = {}) {
  MBK_EXPECTS(std::isfinite(volume_m3) && volume_m3 > 0, "volume_m3", volume_m3, "expected a positive volume");
  MBK_EXPECTS(std::isfinite(height_m) && height_m > 0, "height_m", height_m, "expected a positive height");
  MBK_EXPECTS(std::isfinite(opt.density_kg_m3) && opt.density_kg_m3 > 0, "density_kg_m3", opt.density_kg_m3,
              "expected a positive density");
  weight_estimate e;
  e.model = opt.model;
  const double h2 = height_m * height_m;
  const double w_ext = opt.density_kg_m3 * volume_m3;
  switch (opt.model) {
    case weight_model::density_only: e.weight_kg = w_ext; break;
    case weight_model::paper_eq5: {
      const double bmi_cal = w_ext / h2;
      e.weight_kg = w_ext + (bmi_cal - bmi_category_median(classify_bmi(bmi_cal))) * h2;
      break;
    }
    case weight_model::body_fat: {
      MBK_EXPECTS(std::isnan(opt.age_years) || (opt.age_years >= 0 && opt.age_years < 150), "age_years", opt.age_years,
                  "expected an age in years, or NaN for unknown");
      e.age_years_used = std::isnan(opt.age_years) ? 30.0 : opt.age_years;
      e.gas_volume_m3 = std::isnan(opt.gas_volume_m3) ? predicted_gas_volume_m3(height_m, e.age_years_used, opt.subject_sex)
                                                      : opt.gas_volume_m3;
      MBK_EXPECTS(e.gas_volume_m3 >= 0 && e.gas_volume_m3 < volume_m3, "gas_volume_m3", e.gas_volume_m3,
                  "expected a gas volume in [0, mesh volume)");
      double w = w_ext;
      for (e.iterations = 1; e.iterations <= opt.max_iterations; ++e.iterations) {
        e.body_fat_percent = deurenberg_body_fat_percent(w / h2, e.age_years_used, opt.subject_sex);
        e.tissue_density_kg_m3 = siri_density_kg_m3(e.body_fat_percent);
        const double next = e.tissue_density_kg_m3 * (volume_m3 - e.gas_volume_m3);
        const bool done = std::abs(next - w) <= opt.tolerance_kg;
        w = next;
        if (done) {
          e.converged = true;
          break;
        }
      }
      e.weight_kg = e.converged ? w : missing();
      break;
    }
  }
  e.bmi = e.weight_kg / h2;
  e.stature_m = height_m;
  e.density_kg_m3 = e.weight_kg / volume_m3;
  if (opt.model != weight_model::body_fat) e.converged = true;
  return e;
}

}  // namespace mbk::anthropometry
