#pragma once
// The reference pipeline's configuration: every parameter in one TOML file with documented
// defaults (`mbk pipeline --print-config` prints them). Unknown keys are errors (a misspelt key
// would otherwise silently keep its default), and every value is range-checked with a message
// that names the file, the key and what was expected.

#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mbk/core/error.hpp"

namespace mbk::pipeline {

struct config {
  // [project]
  std::string trial_name;  ///< default: the project folder's name
  double frame_rate = 30;  ///< Hz of the videos (OpenPose JSON files carry no time)
  // [triangulation]
  double likelihood_threshold = 0.3;
  double reprojection_error_px = 15;
  int min_cameras = 2;
  bool undistort = true;
  int max_gap = 10;  ///< frames filled by cubic interpolation after triangulation
  bool reject_spikes = true;  ///< outlier identifier on the 3D keypoints (pipeline/outliers.hpp)
  int spike_half_window = 7;
  double spike_k = 3;
  double spike_floor_m = 0.03;
  // [filtering]
  std::string filter = "butterworth";  ///< butterworth | none
  int filter_order = 4;                ///< overall (order/2 forward and backward)
  double cutoff_hz = 6;
  std::string cutoff_selection = "least-risk";  ///< fixed (cutoff_hz) | residual (Winter) | least-risk, per keypoint
  double min_cutoff_hz = 1, max_cutoff_hz = 12;  ///< the residual analysis's candidate range
  // [augmentation]
  /// Folders of marker augmenters (mbk model format, e.g. OpenCap's lower- and upper-body v0.3
  /// models converted by tools/keras_to_mbk.py), run in order; empty: the stage is skipped.
  std::vector<std::string> augmenters;
  double augmented_marker_weight = 1;  ///< IK weight of each augmented marker (keypoints: 1)
  std::vector<std::string> augmented_bodies;  ///< bodies whose augmented markers enter IK; empty: all
  // [subject]
  double height_m = 0;  ///< 0: estimated from the keypoints
  double mass_kg = 0;   ///< 0: estimated from the body volume
  double sex = 0;       ///< -1 female, +1 male, 0 unknown
  // [scaling]
  bool scale = true;             ///< scale the built-in model's segments to the keypoints
  double static_fraction = 0.1;  ///< share of the frames, the most upright, used as the static pose
  // [kinematics]
  double ik_accuracy = 1e-5;
  /// Weak priors (OpenSim IK coordinate tasks towards the default value 0): weights in the IK
  /// objective's units (m^2 per rad^2 with the normalised marker term).
  double pelvis_tilt_prior = 1e-4;
  /// Equal to the tilt prior: where the keypoints leave the trunk's flexion to be split between
  /// pelvis and lumbar spine, the split is even (a lumbar-to-pelvis ratio near 1 at full forward
  /// flexion). Pose2Sim's BODY_25B setup puts 0.1 on L5_S1_Flex_Ext.
  double lumbar_prior = 1e-4;
  /// The pelvis tilt measured on the silhouettes (pipeline/pelvis_tilt.hpp) when the project has
  /// masks and the anthropometry stage fitted the body to them.
  /// Per-frame IK weights of the keypoints from their detections' confidence
  /// (pipeline/keypoint_weights.hpp); false: OpenSim's constant weights.
  bool confidence_weights = true;
  double confidence_floor = 0.05;  ///< weight of a sample with no kept view, and the least weight
  /// The IK motion's coordinates low-passed, each at its own least-risk cut-off
  /// (pipeline/filtering.hpp's smooth_each_coordinate), before kinetics and the report.
  bool smooth_coordinates = true;
  double ik_robust_scale_m = 0.02;  ///< Cauchy scale of robust IK (0: plain least squares)
  bool pelvis_from_silhouettes = true;
  int pelvis_frame_step = 3;       ///< refine every n-th frame, interpolate between
  double pelvis_search_deg = 8;    ///< tilt offsets searched around IK's
  // [anthropometry]
  bool silhouettes = true;          ///< fit the body's girth to masks/ when the project has them
  int silhouette_frames = 4;        ///< frames whose silhouettes are fitted
  bool silhouette_fit_sex = true;   ///< fit the body's sex parameter too when [subject] sex = 0
  double silhouette_loss_px = 4;    ///< Huber scale of the outline distance
  int silhouette_crop_margin_px = 24;
  bool visual_hull = true;          ///< the visual-hull volume check
  double hull_cell_m = 0.02;
  int hull_refinements = 2;
  // [kinetics]
  bool kinetics = true;                           ///< inverse dynamics with an estimated ground reaction
  std::string kinetics_filter = "butterworth-spline";  ///< opensim | butterworth-spline | butterworth-central
  double kinetics_cutoff_hz = 6;                  ///< low-pass of the IK coordinates before differentiating (<= 0: none)
  double extensor_moment_arm_m = 0.05;            ///< L5/S1 single-equivalent-muscle moment arm
  double hand_load_kg = 0;                        ///< a mass carried in both hands throughout

  /// The documented default configuration (what --print-config writes).
  [[nodiscard]] static std::string documented_defaults();
};

namespace detail::config_impl {

inline void fail(const std::string& file, const toml::node& n, const std::string& key, const std::string& what) {
  throw parse_error(file, static_cast<std::size_t>(n.source().begin.line), key, what);
}

template <class T>
void read_number(const std::string& file, const toml::table& t, const std::string& section, const char* key, T& out,
                 double lo, double hi) {
  const toml::node* n = t.get(key);
  if (!n) return;
  const std::string name = section + "." + key;
  std::optional<double> v;
  if (const auto i = n->value<std::int64_t>()) v = double(*i);
  else if (const auto d = n->value<double>()) v = *d;
  if (!v) fail(file, *n, name, "expected a number");
  if (!(*v >= lo && *v <= hi)) fail(file, *n, name, "expected a value in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  out = static_cast<T>(*v);
}

inline void read_bool(const std::string& file, const toml::table& t, const std::string& section, const char* key, bool& out) {
  const toml::node* n = t.get(key);
  if (!n) return;
  const auto v = n->value<bool>();
  if (!v) fail(file, *n, section + "." + key, "expected true or false");
  out = *v;
}

inline void read_string(const std::string& file, const toml::table& t, const std::string& section, const char* key,
                        std::string& out) {
  const toml::node* n = t.get(key);
  if (!n) return;
  const auto v = n->value<std::string>();
  if (!v) fail(file, *n, section + "." + key, "expected a string");
  out = *v;
}

/// A string or an array of strings.
inline void read_strings(const std::string& file, const toml::table& t, const std::string& section, const char* key,
                         std::vector<std::string>& out) {
  const toml::node* n = t.get(key);
  if (!n) return;
  out.clear();
  if (const auto v = n->value<std::string>()) {
    out.push_back(*v);
    return;
  }
  const toml::array* a = n->as_array();
  if (!a) fail(file, *n, section + "." + key, "expected a string or an array of strings");
  for (const auto& e : *a) {
    const auto v = e.value<std::string>();
    if (!v) fail(file, e, section + "." + key, "expected an array of strings");
    out.push_back(*v);
  }
}

inline void only_keys(const std::string& file, const toml::table& t, const std::string& section,
                      std::initializer_list<std::string_view> keys) {
  for (const auto& [k, n] : t) {
    bool known = false;
    for (auto key : keys) known = known || k.str() == key;
    if (!known) fail(file, n, section + "." + std::string(k.str()), "unknown key (see mbk pipeline --print-config)");
  }
}

}  // namespace detail::config_impl

/// Reads a configuration file over the defaults.
[[nodiscard]] inline config read_config(const std::filesystem::path& path) {
  using namespace detail::config_impl;
  const std::string file = path.string();
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw parse_error(file, static_cast<std::size_t>(e.source().begin.line), "", std::string(e.description()));
  }
  config c;
  for (const auto& [k, n] : root) {
    const std::string section(k.str());
    const toml::table* t = n.as_table();
    if (!t) fail(file, n, section, "expected a [section]");
    if (section == "project") {
      only_keys(file, *t, section, {"trial_name", "frame_rate"});
      read_string(file, *t, section, "trial_name", c.trial_name);
      read_number(file, *t, section, "frame_rate", c.frame_rate, 1, 1000);
    } else if (section == "triangulation") {
      only_keys(file, *t, section, {"likelihood_threshold", "reprojection_error_px", "min_cameras", "undistort", "max_gap",
                                    "reject_spikes", "spike_half_window", "spike_k", "spike_floor_m"});
      read_bool(file, *t, section, "reject_spikes", c.reject_spikes);
      read_number(file, *t, section, "spike_half_window", c.spike_half_window, 2, 1000);
      read_number(file, *t, section, "spike_k", c.spike_k, 0.5, 100);
      read_number(file, *t, section, "spike_floor_m", c.spike_floor_m, 0, 10);
      read_number(file, *t, section, "likelihood_threshold", c.likelihood_threshold, 0, 1);
      read_number(file, *t, section, "reprojection_error_px", c.reprojection_error_px, 0, 1e4);
      read_number(file, *t, section, "min_cameras", c.min_cameras, 2, 64);
      read_bool(file, *t, section, "undistort", c.undistort);
      read_number(file, *t, section, "max_gap", c.max_gap, 0, 1e6);
    } else if (section == "filtering") {
      only_keys(file, *t, section, {"filter", "order", "cutoff_hz", "cutoff_selection", "min_cutoff_hz", "max_cutoff_hz"});
      read_string(file, *t, section, "filter", c.filter);
      if (c.filter != "butterworth" && c.filter != "none")
        fail(file, *t->get("filter"), "filtering.filter", "expected \"butterworth\" or \"none\"");
      read_number(file, *t, section, "order", c.filter_order, 2, 16);
      if (c.filter_order % 2 != 0) fail(file, *t->get("order"), "filtering.order", "expected an even overall order");
      read_number(file, *t, section, "cutoff_hz", c.cutoff_hz, 0.01, 500);
      read_string(file, *t, section, "cutoff_selection", c.cutoff_selection);
      if (c.cutoff_selection != "fixed" && c.cutoff_selection != "residual" && c.cutoff_selection != "least-risk")
        fail(file, *t->get("cutoff_selection"), "filtering.cutoff_selection",
             "expected \"fixed\", \"residual\" or \"least-risk\"");
      read_number(file, *t, section, "min_cutoff_hz", c.min_cutoff_hz, 0.1, 250);
      read_number(file, *t, section, "max_cutoff_hz", c.max_cutoff_hz, 0.2, 250);
      if (!(c.max_cutoff_hz > c.min_cutoff_hz))
        fail(file, *t->get(t->contains("max_cutoff_hz") ? "max_cutoff_hz" : "min_cutoff_hz"), "filtering.max_cutoff_hz",
             "expected max_cutoff_hz > min_cutoff_hz");
    } else if (section == "augmentation") {
      only_keys(file, *t, section, {"model", "marker_weight", "bodies"});
      read_strings(file, *t, section, "bodies", c.augmented_bodies);
      read_strings(file, *t, section, "model", c.augmenters);
      read_number(file, *t, section, "marker_weight", c.augmented_marker_weight, 0, 1e3);
    } else if (section == "subject") {
      only_keys(file, *t, section, {"height_m", "mass_kg", "sex"});
      read_number(file, *t, section, "height_m", c.height_m, 0, 2.5);
      read_number(file, *t, section, "mass_kg", c.mass_kg, 0, 300);
      read_number(file, *t, section, "sex", c.sex, -1, 1);
    } else if (section == "scaling") {
      only_keys(file, *t, section, {"enabled", "static_fraction"});
      read_bool(file, *t, section, "enabled", c.scale);
      read_number(file, *t, section, "static_fraction", c.static_fraction, 1e-3, 1);
    } else if (section == "kinematics") {
      only_keys(file, *t, section, {"ik_accuracy", "pelvis_tilt_prior", "lumbar_prior", "confidence_weights", "confidence_floor", "robust_scale_m", "smooth_coordinates", "pelvis_from_silhouettes",
                                    "pelvis_frame_step", "pelvis_search_deg"});
      read_number(file, *t, section, "ik_accuracy", c.ik_accuracy, 1e-12, 1);
      read_number(file, *t, section, "pelvis_tilt_prior", c.pelvis_tilt_prior, 0, 1e3);
      read_number(file, *t, section, "lumbar_prior", c.lumbar_prior, 0, 1e3);
      read_bool(file, *t, section, "confidence_weights", c.confidence_weights);
      read_number(file, *t, section, "confidence_floor", c.confidence_floor, 1e-3, 1);
      read_number(file, *t, section, "robust_scale_m", c.ik_robust_scale_m, 0, 1);
      read_bool(file, *t, section, "smooth_coordinates", c.smooth_coordinates);
      read_bool(file, *t, section, "pelvis_from_silhouettes", c.pelvis_from_silhouettes);
      read_number(file, *t, section, "pelvis_frame_step", c.pelvis_frame_step, 1, 1000);
      read_number(file, *t, section, "pelvis_search_deg", c.pelvis_search_deg, 1, 30);
    } else if (section == "anthropometry") {
      only_keys(file, *t, section, {"silhouettes", "frames", "fit_sex", "loss_scale_px", "crop_margin_px", "visual_hull", "hull_cell_m",
                                    "hull_refinements"});
      read_bool(file, *t, section, "silhouettes", c.silhouettes);
      read_number(file, *t, section, "frames", c.silhouette_frames, 1, 64);
      read_bool(file, *t, section, "fit_sex", c.silhouette_fit_sex);
      read_number(file, *t, section, "loss_scale_px", c.silhouette_loss_px, 0.1, 100);
      read_number(file, *t, section, "crop_margin_px", c.silhouette_crop_margin_px, 2, 1000);
      read_bool(file, *t, section, "visual_hull", c.visual_hull);
      read_number(file, *t, section, "hull_cell_m", c.hull_cell_m, 0.002, 0.2);
      read_number(file, *t, section, "hull_refinements", c.hull_refinements, 0, 5);
    } else if (section == "kinetics") {
      only_keys(file, *t, section, {"enabled", "filter", "cutoff_hz", "extensor_moment_arm_m", "hand_load_kg"});
      read_bool(file, *t, section, "enabled", c.kinetics);
      read_string(file, *t, section, "filter", c.kinetics_filter);
      if (c.kinetics_filter != "opensim" && c.kinetics_filter != "butterworth-spline" && c.kinetics_filter != "butterworth-central")
        fail(file, *t->get("filter"), "kinetics.filter", "expected \"opensim\", \"butterworth-spline\" or \"butterworth-central\"");
      read_number(file, *t, section, "cutoff_hz", c.kinetics_cutoff_hz, -1, 500);
      read_number(file, *t, section, "extensor_moment_arm_m", c.extensor_moment_arm_m, 0.01, 0.2);
      read_number(file, *t, section, "hand_load_kg", c.hand_load_kg, 0, 100);
    } else {
      fail(file, n, section,
           "unknown section (expected project, triangulation, filtering, augmentation, subject, scaling, kinematics, "
           "anthropometry, kinetics)");
    }
  }
  return c;
}

inline std::string config::documented_defaults() {
  return R"(# mbk pipeline configuration. Every key is optional; these are the defaults.

[project]
# trial_name = "my_trial"     # output file stem; default: the project folder's name
frame_rate = 30               # Hz of the videos the keypoints come from

[triangulation]
likelihood_threshold = 0.3    # views with a lower keypoint confidence are ignored (Pose2Sim: 0.3)
reprojection_error_px = 15    # mean reprojection error above which cameras are excluded (Pose2Sim: 15)
min_cameras = 2               # fewest cameras a point may be triangulated from
undistort = true              # undistort the keypoints before the DLT
max_gap = 10                  # longest gap (frames) filled by cubic interpolation
reject_spikes = true          # outlier identifier on the 3D keypoints before gap filling:
spike_half_window = 7         #   window of 2 h + 1 frames centred on each sample,
spike_k = 3                   #   reject beyond k robust standard deviations (1.4826 MAD)
spike_floor_m = 0.03          #   of a local quadratic's residuals, and never closer than this
                              #   to its prediction (m)

[filtering]
filter = "butterworth"        # "butterworth" (zero lag) or "none"
order = 4                     # overall order: order/2 forward and backward (Pose2Sim's convention)
cutoff_selection = "least-risk" # each keypoint's own cut-off: the candidate of least Stein risk
                              # (estimated error) in a residual analysis of its x, y, z; "residual":
                              # Winter's crossing in that analysis; "fixed": cutoff_hz for all
cutoff_hz = 6                 # the fixed cut-off, and the fallback of a keypoint the analysis cannot
                              # decide (the method: 4th order, 6 Hz)
min_cutoff_hz = 1             # the analysis's candidates: min .. max in 0.5 Hz steps
max_cutoff_hz = 12            #   (max below half the frame rate)

[augmentation]
# Marker augmenters (mbk's model format: tools/keras_to_mbk.py converts OpenCap's Keras
# models) run in order on the filtered keypoints; their markers are placed on the scaled model
# from the upright frames and join the keypoints in IK. Unset: the stage is skipped.
# model = ["path/to/v0.3_lower", "path/to/v0.3_upper"]   # a folder or an array of folders
marker_weight = 1             # IK weight of each augmented marker (each keypoint weighs 1)
# bodies = ["pelvis", "torso"] # only the augmented markers on these model bodies enter IK; unset: all

[subject]
height_m = 0                  # 0: estimated from the keypoints (head top to the floor)
mass_kg = 0                   # 0: estimated from the body volume x density
sex = 0                       # -1 female, +1 male, 0 unknown (the average body)

[scaling]
enabled = true                # scale the built-in model's segments to the keypoint distances
static_fraction = 0.1         # the most upright 10 % of the frames stand in for a static trial

[kinematics]
ik_accuracy = 1e-5            # IK convergence (OpenSim's accuracy)
# Weak priors: OpenSim IK coordinate tasks pulling a coordinate towards 0, weights in the IK
# objective's units (the marker term is the weighted mean squared error, m^2; a prior costs
# weight/2 * angle^2 with the angle in radians). Two hip keypoints lie on the pelvis tilt axis,
# so the tilt is only seen through the lumbar joint's small lever and trades off against hip
# flexion and lumbar flexion; the tilt prior keeps IK out of that flat valley (1e-4: 30 deg of
# tilt cost as much as 3.7 mm of mean marker error). The lumbar prior, equal to it, makes the
# split of the trunk's flexion that the keypoints cannot see an even one between pelvis and lumbar
# spine (the two priors' minimum for a given sum; a lumbar-to-pelvis ratio near 1 at full forward
# flexion). Chosen on synthetic captures (seed 1; docs/accuracy_diagnostics.md, third pass) and
# checked on held-out ones (seed 2: hip RMSE over the five tasks 4.9 -> 3.6 deg). Pose2Sim's
# BODY_25B setup instead puts 0.1 on the lumbar flexion alone, which holds the lumbar near 0 and
# biases real trunk flexion.
pelvis_tilt_prior = 1e-4
lumbar_prior = 1e-4
# Each keypoint weighs in IK, frame by frame, the mean detection confidence of the views it was
# triangulated from (a knee behind a carried box gives way to the chain through hip and ankle);
# a sample with no kept view (filled, or left missing) weighs confidence_floor.
confidence_weights = true
confidence_floor = 0.05
# Robust IK: two re-solves with each keypoint's weight times 1 / (1 + (e / robust_scale_m)^2),
# e its distance from the previous solution, so that a mis-triangulated keypoint (tens of cm off
# behind a box) stops pulling the pose; 0: OpenSim's plain least squares.
robust_scale_m = 0.02
# The motion's coordinates, once solved (and the pelvis tilt measured), are each low-passed at
# the cut-off of least estimated error for their own noise, like the keypoints before IK (a joint
# angle moves slower than its segments' keypoints: an elbow's angle barely changes in an arm
# swing); the [filtering] section's order and candidate range.
smooth_coordinates = true
# The split the priors make is the hip angles' largest error (the hip flexion is the thigh
# relative to the pelvis). With masks, the pelvis tilt is measured on the silhouettes after the
# anthropometry stage fitted the body: along the tilt, with the keypoints kept fitted, the tilt
# whose posed body's outline best matches the masks (examples/cli/pipeline/pelvis_tilt.hpp).
pelvis_from_silhouettes = true
pelvis_frame_step = 3         # measured every 3rd frame, interpolated between
pelvis_search_deg = 8         # offsets searched around the priors' tilt (+- deg)

[anthropometry]
# With masks/<camera>/*.png in the project (binary person masks, e.g. mbk synth's), the built-in
# body's girth is fitted to the silhouettes of a few frames (poses from a body fit to the 3D
# keypoints, held), and the weight is the fitted body's (its volume through the body_fat weight
# model); without masks the weight is a population prior (the mean girth at the stature), and the
# report says so.
silhouettes = true            # false: always the population prior
frames = 4                    # frames fitted, spread over the trial (every keypoint triangulated)
fit_sex = true                # with [subject] sex = 0 (unknown), fit the body's sex parameter
                              # with the girth (the proportions of hips, shoulders and buttocks)
loss_scale_px = 4             # Huber scale of the outline distance (pixels)
crop_margin_px = 24           # each view is fitted in its mask's bounding box plus this margin
visual_hull = true            # independent check: visual-hull volume of the masks per frame
hull_cell_m = 0.02            # its coarse voxel (m): finer than the thinnest limb seen
hull_refinements = 2          # splits of the voxels on the hull's boundary (cell / 4)

[kinetics]
enabled = true                # inverse dynamics of the IK motion (writes loads.sto, lumbar_load.json)
# The built-in model as the scaling stage scaled it, with de Leva (1996) segment masses, centres
# of mass and radii of gyration for the anthropometry stage's body mass; no force plates: the
# ground reaction is estimated from the whole-body momentum and shared between the feet by
# contact and the centre of pressure (kinetics/estimated_ground_reaction.hpp).
filter = "butterworth-spline" # coordinate differentiation: "butterworth-spline" (zero-lag
                              # Butterworth, then a cubic spline), "butterworth-central"
                              # (central differences) or "opensim" (InverseDynamicsTool's)
cutoff_hz = 6                 # low-pass of the coordinates before differentiating (<= 0: none)
extensor_moment_arm_m = 0.05  # L5/S1 erector-spinae moment arm (Chaffin et al.)
hand_load_kg = 0              # a mass held in both hands for the whole trial (the pipeline
                              # cannot see when a box is held)
)";
}

}  // namespace mbk::pipeline
