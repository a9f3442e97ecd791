// mbk augment: OpenCap-compatible marker augmentation of a TRC file.
//   mbk augment IN.trc --model DIR [--model DIR2 ...] --height 1.72 --mass 70 --out OUT.trc
//               [--feet-on-floor] [--precision single|double]
// Each DIR is a marker augmenter folder (tools/keras_to_mbk.py converts OpenCap's Keras models);
// the output is the input markers followed by every model's markers (augment/augment.hpp).

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "command.hpp"
#include "mbk/augment/augment.hpp"
#include "mbk/io/marker_augmenter.hpp"
#include "mbk/io/trc.hpp"

namespace {

struct augment_request {
  std::string in, out, precision = "single";
  std::vector<std::string> models;
  double height = 0, mass = 0;
  bool feet_on_floor = false;
};

template <class T>
mbk::MarkerTrajectory run(const augment_request& r, const mbk::MarkerTrajectory& in) {
  std::vector<mbk::augment::marker_augmenter<T>> models;
  for (const auto& dir : r.models) models.push_back(mbk::io::read_marker_augmenter<T>(dir));
  mbk::augment::augment_options options;
  options.feet_on_floor = r.feet_on_floor;
  return mbk::augment::augment_trajectory<T>(in, models, {r.height, r.mass}, options);
}

int augment_command(mbk::cli::arguments args) {
  augment_request r;
  mbk::cli::arg_parser p(
      "augment IN.trc --model DIR [--model DIR2 ...] --height M --mass KG --out OUT.trc [options]",
      "Predict anatomical markers from the keypoints of a TRC file with one or more trained marker\n"
      "augmenters (OpenCap's v0.3 lower- and upper-body models, converted with tools/keras_to_mbk.py,\n"
      "or your own) and write the input markers followed by the augmented ones. Frames where a model\n"
      "lacks a keypoint get empty cells for its markers.");
  p.positional("IN.trc", "input keypoints (m, cm or mm)", &r.in);
  p.option("model", "DIR", "marker augmenter folder (repeatable; markers are appended in this order)", &r.models);
  p.option("height", "M", "subject height in metres (required)", &r.height);
  p.option("mass", "KG", "subject mass in kg (required)", &r.mass);
  p.option("out", "OUT.trc", "output marker file (required)", &r.out);
  p.flag("feet-on-floor", "shift every marker vertically (Y) so that the lowest augmented one is at 0.01 m, as OpenCap does",
         &r.feet_on_floor);
  p.choice("precision", {"single", "double"}, "network arithmetic (default single, as Keras)", &r.precision);
  if (!p.parse(args)) return 0;
  if (r.models.empty()) throw mbk::cli::usage_error("missing --model DIR");
  if (!(r.height > 0) || !std::isfinite(r.height)) throw mbk::cli::usage_error("--height: expected a positive height in metres");
  if (!(r.mass > 0) || !std::isfinite(r.mass)) throw mbk::cli::usage_error("--mass: expected a positive mass in kg");
  if (r.out.empty()) throw mbk::cli::usage_error("missing --out OUT.trc");
  if (!r.out.ends_with(".trc")) throw mbk::cli::usage_error("--out: expected a .trc file name, got '" + r.out + "'");

  mbk::io::trc_file f = mbk::io::read_trc_file(r.in);
  const mbk::MarkerTrajectory out = r.precision == "single" ? run<float>(r, f.trajectory) : run<double>(r, f.trajectory);
  mbk::index_t incomplete = 0;
  for (mbk::index_t i = 0; i < out.frames(); ++i)
    incomplete += out.frame(i).bottomRows(out.markers() - f.trajectory.markers()).hasNaN() ? 1 : 0;
  f.header.file_name.clear();  // line 1 names the file written
  mbk::io::write_trc(r.out, out, f.header);
  std::cerr << "wrote " << r.out << " (" << out.frames() << " frames, " << f.trajectory.markers() << " + "
            << out.markers() - f.trajectory.markers() << " markers)\n";
  if (incomplete > 0)
    std::cerr << "warning: " << incomplete << " frames lack a keypoint some model needs: their augmented markers are empty\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("augment", "add anatomical markers predicted by trained augmenters (OpenCap) to a TRC file", augment_command);
