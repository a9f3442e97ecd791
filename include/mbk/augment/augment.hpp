#pragma once
// Marker augmentation of a trajectory (OpenCap's augmenter, v0.3 compatible): run one or more
// marker_augmenters over a keypoint trajectory and append the markers they predict.
//
// OpenCap's procedure (utilsAugmenter.augmentTRC), which augment_trajectory reproduces:
//  1. each model reads its keypoints relative to the reference (midHip), divided by the height,
//     with height and mass appended, standardised with its mean and std, over the whole sequence;
//  2. its outputs are multiplied by the height and the reference is added back;
//  3. the result is the input markers followed by every model's markers, in model order;
//  4. optionally ("feet on floor"), every marker, input and augmented, is shifted vertically by
//     the same amount so that the lowest augmented marker over the whole trial sits at 0.01 m.
// Missing data: a frame where any keypoint a model needs is missing (NaN) gets NaN for that
// model's markers, and each run of complete frames is processed as a sequence of its own (an LSTM
// would otherwise carry the NaN into every later frame). OpenCap has no such case: its input is
// gap-filled. Lengths are converted from the trajectory's units (m, cm or mm) to metres for the
// network and back.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "mbk/augment/marker_augmenter.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/nn/sequential.hpp"

namespace mbk::augment {

struct augment_options {
  bool feet_on_floor = false;  ///< shift every marker so the lowest augmented one is at floor_height
  double floor_height_m = 0.01;  ///< OpenCap's value
  index_t vertical_axis = 1;   ///< 0, 1 or 2: Y in TRC files (Y-up)
};

/// Metres per unit of a trajectory's length unit ("m", "cm", "mm"); throws mbk::invalid_argument
/// for anything else.
[[nodiscard]] inline double metres_per_unit(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  throw_invalid_argument("trajectory units", units, "expected m, cm or mm");
}

/// Scratch buffers of predict_markers, reusable across calls and models of the same scalar type.
template <std::floating_point T>
struct augment_workspace {
  nn::sequence_batch<T> input, output;
  nn::sequential_workspace<T> network;
};

namespace detail {

inline void check_subject(const subject& s) {
  MBK_EXPECTS(std::isfinite(s.height_m) && s.height_m > 0, "height", s.height_m, "expected a positive height in metres");
  MBK_EXPECTS(std::isfinite(s.mass_kg) && s.mass_kg > 0, "mass", s.mass_kg, "expected a positive mass in kg");
}

/// Index in `in` of every name, or an invalid_argument listing all missing ones.
inline std::vector<index_t> marker_indices(const MarkerTrajectory& in, const std::vector<std::string>& names) {
  std::vector<index_t> idx;
  std::string missing;
  for (const auto& n : names) {
    const auto i = in.marker_index(n);
    if (i) idx.push_back(*i);
    else missing.append(missing.empty() ? "" : ", ").append(n);
  }
  if (!missing.empty())
    throw_invalid_argument("trajectory markers", std::to_string(in.markers()) + " markers",
                           "expected the markers the augmenter reads; missing: " + missing);
  return idx;
}

}  // namespace detail

/// The markers `model` predicts for every frame of `in` (same frames, times, rate and units), NaN
/// where a needed keypoint is missing. Throws mbk::invalid_argument for a bad subject, units, or
/// a trajectory that lacks a needed marker.
template <std::floating_point T>
[[nodiscard]] MarkerTrajectory predict_markers(const marker_augmenter<T>& model, const MarkerTrajectory& in,
                                               const subject& s, augment_workspace<T>& ws) {
  detail::check_subject(s);
  const double to_m = metres_per_unit(in.units());
  const auto& io = model.io();
  const std::vector<index_t> required = detail::marker_indices(in, model.required_markers());  // lists all missing
  const std::vector<index_t> inputs = detail::marker_indices(in, io.input_markers);
  const std::vector<index_t> reference = detail::marker_indices(in, io.reference_of);

  MarkerTrajectory out(io.output_markers, in.frames(), in.rate_hz(), in.units());
  out.set_first_frame(in.first_frame());
  std::copy(in.times().begin(), in.times().end(), out.times().begin());

  const auto complete = [&](index_t f) {
    for (index_t m : required)
      if (!in.at(f, m).allFinite()) return false;
    return true;
  };
  const auto reference_at = [&](index_t f) {
    Vec3<double> r = Vec3<double>::Zero();
    for (index_t m : reference) r += in.at(f, m);
    return Vec3<double>(r * (to_m / static_cast<double>(reference.size())));
  };

  RowsX3<double> positions(static_cast<index_t>(inputs.size()), 3);
  const index_t outputs = static_cast<index_t>(io.output_markers.size());
  for (index_t begin = 0; begin < in.frames();) {
    if (!complete(begin)) {
      ++begin;
      continue;
    }
    index_t end = begin + 1;
    while (end < in.frames() && complete(end)) ++end;
    // One run of complete frames [begin, end): one sequence through the network.
    ws.input.resize(1, end - begin, model.feature_count());
    for (index_t f = begin; f < end; ++f) {
      for (std::size_t k = 0; k < inputs.size(); ++k) positions.row(static_cast<index_t>(k)) = in.at(f, inputs[k]).transpose() * to_m;
      model.features(positions, reference_at(f), s, ws.input.step(0, f - begin));
    }
    model.network().predict(ws.input, ws.output, ws.network);
    for (index_t f = begin; f < end; ++f) {
      const Vec3<double> r = reference_at(f);
      for (index_t j = 0; j < outputs; ++j) out.at(f, j) = model.marker_position(ws.output.step(0, f - begin), j, r, s) / to_m;
    }
    begin = end;
  }
  return out;
}

/// `in` followed by the markers of every model (in order), then the optional feet-on-floor shift
/// (OpenCap's procedure, see the file comment). Throws mbk::invalid_argument as predict_markers,
/// and when a predicted marker's name is already taken (by an input or another model's marker).
template <std::floating_point T>
[[nodiscard]] MarkerTrajectory augment_trajectory(const MarkerTrajectory& in, std::span<const marker_augmenter<T>> models,
                                                  const subject& s, const augment_options& options = {}) {
  MBK_EXPECTS(!models.empty(), "models", "none", "expected at least one augmenter");
  MBK_EXPECTS(options.vertical_axis >= 0 && options.vertical_axis < 3, "vertical_axis", options.vertical_axis,
              "expected 0 (X), 1 (Y) or 2 (Z)");
  MBK_EXPECTS(std::isfinite(options.floor_height_m), "floor_height_m", options.floor_height_m, "expected a finite height");
  std::vector<std::string> names = in.marker_names();
  for (const auto& m : models)
    for (const auto& n : m.output_markers()) {
      MBK_EXPECTS(std::find(names.begin(), names.end(), n) == names.end(), "augmented marker", n,
                  "expected a name not already in the trajectory or predicted by an earlier model");
      names.push_back(n);
    }

  std::vector<MarkerTrajectory> predicted;
  augment_workspace<T> ws;
  for (const auto& m : models) predicted.push_back(predict_markers(m, in, s, ws));

  MarkerTrajectory out(names, in.frames(), in.rate_hz(), in.units());
  out.set_first_frame(in.first_frame());
  std::copy(in.times().begin(), in.times().end(), out.times().begin());
  for (index_t f = 0; f < in.frames(); ++f) {
    index_t col = 0;
    out.frame(f).topRows(in.markers()) = in.frame(f);
    col += in.markers();
    for (const auto& p : predicted) {
      out.frame(f).middleRows(col, p.markers()) = p.frame(f);
      col += p.markers();
    }
  }

  if (options.feet_on_floor) {
    // Lowest augmented marker over the whole trial (missing samples ignored).
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& p : predicted)
      for (index_t f = 0; f < p.frames(); ++f)
        for (index_t m = 0; m < p.markers(); ++m) {
          const double v = p.at(f, m)(options.vertical_axis);
          if (std::isfinite(v)) lowest = std::min(lowest, v);
        }
    if (std::isfinite(lowest)) {
      const double shift = options.floor_height_m / metres_per_unit(in.units()) - lowest;
      auto channels = out.channels_view();
      for (index_t m = 0; m < out.markers(); ++m) channels.col(3 * m + options.vertical_axis).array() += shift;
    }
  }
  return out;
}

}  // namespace mbk::augment
