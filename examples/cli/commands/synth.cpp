// mbk synth: write a synthetic four-camera capture with ground truth (issue 11's command line):
//   mbk synth --out DIR [--task walk|lean|bend|squat|lift] [--seed N] [--noise-px S]
//             [--occlusion P] [--outliers P] [--swaps P] [--fps 30] [--duration S]
//             [--subject stature=1.75,mass=78,sex=m] [--no-masks]

#include <chrono>
#include <iostream>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "mbk/io/synthetic_trial.hpp"
#include "mbk/io/text.hpp"

namespace {

/// "stature=1.75,mass=78,sex=m" (any subset, any order).
mbk::synth::subject_options parse_subject(const std::string& spec) {
  mbk::synth::subject_options s;
  std::string_view rest = spec;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos)
      throw mbk::cli::usage_error("--subject: expected key=value items (stature, mass, sex), got '" + std::string(item) + "'");
    const std::string_view key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "sex") {
      if (value == "m" || value == "male") s.sex = 1.0;
      else if (value == "f" || value == "female") s.sex = -1.0;
      else if (const auto x = mbk::io::parse_double(value); x && *x >= -1 && *x <= 1) s.sex = *x;
      else throw mbk::cli::usage_error("--subject sex=" + std::string(value) + ": expected m, f or a number in [-1, 1]");
      continue;
    }
    const auto x = mbk::io::parse_double(value);
    if (key == "stature" && x && *x >= 1.0 && *x <= 2.3) s.stature = *x;
    else if (key == "mass" && x && *x >= 20 && *x <= 250) s.mass = *x;
    else
      throw mbk::cli::usage_error("--subject " + std::string(item) +
                                  ": expected stature=1.0..2.3 (m), mass=20..250 (kg) or sex=m|f");
  }
  return s;
}

void check_rate(const char* flag, double p) {
  if (!(p >= 0 && p <= 1)) throw mbk::cli::usage_error(std::string("--") + flag + ": expected a probability in [0, 1]");
}

int synth_command(mbk::cli::arguments args) {
  mbk::synth::capture_options o;
  std::string out, task = "lift", subject;
  int seed = 1;
  bool no_masks = false;
  mbk::cli::arg_parser p("synth --out DIR [options]",
                         "Write a synthetic capture of the built-in subject doing a task, seen by the method's four\n"
                         "cameras, as a Pose2Sim-style trial with its ground truth (calibration/, pose/, masks/,\n"
                         "ground_truth/). Deterministic for a seed.");
  p.option("out", "DIR", "trial folder to create (required)", &out);
  p.choice("task", {"walk", "lean", "bend", "squat", "lift"}, "task (default lift: squat, lift a box, drop it)", &task);
  p.option("seed", "N", "random seed of the detector model (default 1)", &seed);
  p.option("noise-px", "S", "pixel noise standard deviation (default 2)", &o.detection.noise_px);
  p.option("occlusion", "P", "extra occlusion rate per observation (default 0.10)", &o.detection.occlusion);
  p.option("outliers", "P", "outlier rate per observation (default 0.02)", &o.detection.outliers);
  p.option("swaps", "P", "left/right swap rate per view (default 0)", &o.detection.swaps);
  p.option("fps", "HZ", "frame rate (default 30)", &o.fps);
  p.option("duration", "S", "length in seconds (default 12)", &o.duration);
  p.option("subject", "SPEC", "stature=1.75,mass=78,sex=m (any subset)", &subject);
  p.flag("no-masks", "do not render the silhouette masks", &no_masks);
  p.option("box-mass", "KG", "mass of the handled box (bend, lift; default 10), in the ground-truth loads", &o.box_mass);
  if (!p.parse(args)) return 0;
  if (out.empty()) throw mbk::cli::usage_error("missing --out DIR");
  if (seed < 0) throw mbk::cli::usage_error("--seed: expected a number >= 0");
  if (!(o.detection.noise_px >= 0 && o.detection.noise_px <= 100))
    throw mbk::cli::usage_error("--noise-px: expected 0..100 pixels");
  check_rate("occlusion", o.detection.occlusion);
  check_rate("outliers", o.detection.outliers);
  check_rate("swaps", o.detection.swaps);
  if (!(o.fps >= 1 && o.fps <= 240)) throw mbk::cli::usage_error("--fps: expected 1..240");
  if (!(o.duration > 0 && o.duration <= 600)) throw mbk::cli::usage_error("--duration: expected 0..600 seconds");
  if (o.duration * o.fps < 2) throw mbk::cli::usage_error("--duration x --fps: expected at least 2 frames");
  if (!(o.box_mass >= 0 && o.box_mass <= 100)) throw mbk::cli::usage_error("--box-mass: expected 0..100 kg");
  if (!subject.empty()) o.subject = parse_subject(subject);
  o.activity = mbk::synth::parse_task(task);
  o.seed = static_cast<std::uint64_t>(seed);
  o.render_masks = !no_masks;
  const auto start = std::chrono::steady_clock::now();
  const auto cap = mbk::io::write_synthetic_trial(out, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "wrote " << out << ": " << task << ", " << cap.motion.q.rows() << " frames x " << cap.cameras.size()
            << " cameras (" << seconds << " s)\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("synth", "write a synthetic four-camera capture with ground truth (Pose2Sim trial layout)", synth_command);
