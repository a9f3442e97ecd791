// mbk kinetics: inverse dynamics of an IK motion on an OpenSim model or the built-in model (OpenSim's
// InverseDynamicsTool): generalised forces written as a .sto with OpenSim's column names, ground
// reactions measured (ExternalLoads xml + data) or estimated from the motion (--grf estimated), a
// hand-held load, and a JSON report of the L5/S1 load.
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "command.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/kinetics_anthropometry.hpp"
#include "mbk/io/lumbar_report.hpp"
#include "mbk/io/opensim_tools.hpp"
#include "mbk/io/osim.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/motion.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"
#include "mbk/kinetics/estimated_ground_reaction.hpp"
#include "mbk/kinetics/measured_loads.hpp"
#include "mbk/kinetics/motion_dynamics.hpp"
#include "mbk/workload/motion_loads.hpp"

namespace {

namespace fs = std::filesystem;
using mbk::index_t;

struct kinetics_request {
  std::string mot, model, setup, grf, grf_setup, grf_out, out, report, anthropometry;
  std::string filter = "opensim";
  double cutoff = 6.0;
  bool cutoff_given = false;
  double hand_load = 0.0;  ///< kg
  std::vector<std::string> load_bodies;
  std::string lumbar_joint;
  double height = 0, mass = 0, sex = 0;  ///< built-in model: stature (m), body mass (kg), -1 female .. 1 male
  bool sex_given = false;
  double floor_height = -1e300;          ///< estimated GRF: floor height along -g (default: from the motion)
  [[nodiscard]] bool builtin() const { return model == "builtin"; }
  [[nodiscard]] bool estimated() const { return grf == "estimated"; }
};

// A path from a setup file: relative to the setup's folder.
std::string relative_to(const std::string& setup, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(setup).parent_path() / path).string();
}

kinetics_request parse_request(mbk::cli::arguments args, bool& help) {
  kinetics_request r;
  double cutoff = -1e300;
  mbk::cli::arg_parser p(
      "kinetics --mot IK.mot --model M.osim|builtin [--anthropometry A.json] [--height H --mass KG] [--setup ID.xml] "
      "[--grf GRF.mot --grf-setup GRF.xml | --grf estimated | --estimate-grf [--grf-out GRF.mot]] "
      "[--hand-load KG --load-body B ...] --out loads.sto [--report report.json]",
      "Inverse dynamics of a motion (OpenSim's InverseDynamicsTool): the coordinates are low-pass\n"
      "filtered and differentiated (--filter opensim: OpenSim's padding, 3rd-order IIR and quintic\n"
      "spline; butterworth-spline / butterworth-central: zero-lag 4th-order Butterworth then a cubic\n"
      "spline or central differences), and the generalised forces are written as <coordinate>_moment\n"
      "or <coordinate>_force columns, time first, at OpenSim's frames. Without ground reactions the\n"
      "whole-body requirement appears in the root joint's residuals. --grf estimated replaces force\n"
      "plates by the whole-body momentum (sum m (a - g) and its moment) shared between the feet by\n"
      "contact (heel / toe markers low and slow) and the lever rule on the centre of pressure\n"
      "(kinetics/estimated_ground_reaction.hpp); --grf-out writes that estimate. --model builtin is the\n"
      "built-in full-body model at --height with de Leva (1996) segment masses for --mass (--sex -1\n"
      "female .. 1 male); --anthropometry A.json takes the stature, body mass, sex and segment masses\n"
      "(centres of mass and inertias of a procedural rest-pose measurement) from `mbk anthropometry`'s\n"
      "or the pipeline's JSON (io/kinetics_anthropometry.hpp; explicit --height / --mass / --sex win,\n"
      "segment masses then scaled to --mass). --setup reads an\n"
      "InverseDynamicsTool setup (model, motion, external loads, cut-off, time range; paths relative to\n"
      "it); explicit options override it. --hand-load KG adds a carried mass split evenly between the\n"
      "--load-body bodies, moving with their origins (force m (g - a)). --report writes the L5/S1 disc\n"
      "compression and shear (single-equivalent-muscle model, NIOSH limits) from the --lumbar-joint\n"
      "reaction, in that joint's child body frame (x anterior, y up).");
  p.option("mot", "IK.mot", "coordinates (an IK result)", &r.mot);
  p.option("model", "M.osim|builtin", "OpenSim model, or the built-in full-body model", &r.model);
  p.option("anthropometry", "A.json", "built-in model: stature, mass, sex and segment masses from this file",
           &r.anthropometry);
  p.option("height", "H", "built-in model: stature, m (default: --anthropometry's, else 1.75)", &r.height);
  p.option("mass", "KG", "built-in model: body mass, kg (required with builtin unless --anthropometry)", &r.mass);
  double sex = -1e300;
  p.option("sex", "S", "built-in model: -1 female .. 1 male (default: --anthropometry's, else 0, the average)", &sex);
  p.option("setup", "ID.xml", "OpenSim InverseDynamicsTool setup", &r.setup);
  p.option("grf", "GRF.mot|estimated", "measured external loads data, or 'estimated' (no force plates)", &r.grf);
  bool estimate_grf = false;
  p.flag("estimate-grf", "the issue's spelling of --grf estimated", &estimate_grf);
  p.option("grf-out", "GRF.mot", "with --grf estimated: write the estimated loads per foot", &r.grf_out);
  p.option("floor-height", "M", "with --grf estimated: floor height (default: the lowest foot marker)", &r.floor_height);
  p.option("grf-setup", "GRF.xml", "OpenSim ExternalLoads document for --grf", &r.grf_setup);
  p.choice("filter", {"opensim", "butterworth-spline", "butterworth-central"}, "coordinate differentiation (default opensim)",
           &r.filter);
  p.option("cutoff", "HZ", "low-pass cut-off for the coordinates (default: the setup's, else 6; < 0: none)", &cutoff);
  p.option("hand-load", "KG", "carried mass (kg)", &r.hand_load);
  p.option("load-body", "B", "body carrying the hand load (repeat for several)", &r.load_bodies);
  p.option("lumbar-joint", "J", "joint whose reaction is the L5/S1 load (default back; torso on builtin)", &r.lumbar_joint);
  p.option("out", "loads.sto", "generalised forces (required)", &r.out);
  p.option("report", "report.json", "L5/S1 load summary", &r.report);
  help = !p.parse(args);
  if (help) return r;
  if (estimate_grf) {
    if (!r.grf.empty() && !r.estimated()) throw mbk::cli::usage_error("--estimate-grf and --grf " + r.grf + " exclude each other");
    r.grf = "estimated";
  }
  if (cutoff != -1e300) {
    r.cutoff = cutoff;
    r.cutoff_given = true;
  }
  if (r.out.empty()) throw mbk::cli::usage_error("missing --out loads.sto");
  if (!r.estimated() && r.grf.empty() != r.grf_setup.empty() && r.setup.empty())
    throw mbk::cli::usage_error("--grf and --grf-setup go together");
  if (r.estimated() && !r.grf_setup.empty()) throw mbk::cli::usage_error("--grf estimated takes no --grf-setup");
  if (!r.grf_out.empty() && !r.estimated()) throw mbk::cli::usage_error("--grf-out applies to --grf estimated");
  if (r.builtin() && !(r.mass > 0) && r.anthropometry.empty())
    throw mbk::cli::usage_error("--model builtin needs --mass KG or --anthropometry A.json");
  if (r.mass < 0) throw mbk::cli::usage_error("--mass: expected a body mass in kg");
  if (!r.builtin() && (r.height != 0 || r.mass != 0 || r.sex_given || !r.anthropometry.empty()))
    throw mbk::cli::usage_error("--height, --mass, --sex and --anthropometry apply to --model builtin");
  if (r.height != 0 && !(r.height > 0.5 && r.height < 3.0)) throw mbk::cli::usage_error("--height: expected a stature in metres");
  r.sex_given = sex != -1e300;
  if (r.sex_given) r.sex = sex;
  if (!(r.sex >= -1 && r.sex <= 1)) throw mbk::cli::usage_error("--sex: expected -1 .. 1");
  if (r.lumbar_joint.empty()) r.lumbar_joint = r.builtin() ? "torso" : "back";
  if (r.hand_load < 0 || (r.hand_load > 0 && r.load_bodies.empty()))
    throw mbk::cli::usage_error("--hand-load: expected a mass >= 0 kg and at least one --load-body");
  return r;
}

// Columns of --grf-out: per foot (r_, l_) force, point and free torque in ground, OpenSim's
// ExternalLoads layout (ground_force_v*, ground_force_p*, ground_torque_*).
std::vector<std::string> estimated_grf_columns() {
  std::vector<std::string> c;
  for (const char* foot : {"r_", "l_"})
    for (const char* q : {"ground_force_v", "ground_force_p", "ground_torque_"})
      for (const char* a : {"x", "y", "z"}) c.push_back(std::string(foot) + q + a);
  return c;
}

void record_estimate(mbk::Storage& s, std::size_t i, double t, const mbk::kinetics::ground_reaction_estimate& e) {
  s.times()[i] = t;
  auto row = s.values().row(static_cast<index_t>(i));
  for (index_t k = 0; k < 2; ++k) {
    const auto& l = e.loads[static_cast<std::size_t>(k)];
    row.segment<3>(9 * k) = l.force.transpose();
    row.segment<3>(9 * k + 3) = l.point.transpose();
    row.segment<3>(9 * k + 6) = l.torque.transpose();
  }
}

// The built-in model of the subject: stature, mass and sex from --anthropometry (explicit
// --height / --mass / --sex win), its measured segments on their bodies (io/kinetics_anthropometry.hpp).
// With an explicit --mass the measured segment masses (and inertias) are scaled to it; with an
// explicit --height that differs from the file's, the measured centres of mass and inertias no
// longer sit on the model's segments and only the masses are kept.
mbk::kinematics::model builtin_subject(const kinetics_request& r) {
  mbk::kinematics::builtin_model_options bo;
  bo.sex = r.sex;
  if (r.height > 0) bo.height = r.height;
  double mass = r.mass;
  std::vector<mbk::kinetics::measured_segment> segments;
  if (!r.anthropometry.empty()) {
    auto a = mbk::io::read_anthropometry_for_kinetics(r.anthropometry);
    if (!(r.height > 0)) bo.height = a.height_m;
    if (!r.sex_given && a.sex) bo.sex = *a.sex;
    if (!(mass > 0)) mass = a.mass_kg;
    const double factor = mass / a.mass_kg;
    const bool same_skeleton = std::abs(bo.height - a.height_m) < 1e-3 && (!a.sex || std::abs(bo.sex - *a.sex) < 1e-9);
    for (auto& s : a.segments) {
      s.mass *= factor;
      if (s.inertia) *s.inertia *= factor;
      if (!same_skeleton) s.center.reset(), s.inertia.reset();
    }
    segments = std::move(a.segments);
    std::cerr << "built-in model from " << r.anthropometry << ": stature " << bo.height << " m, mass " << mass << " kg, sex "
              << bo.sex << ", " << segments.size() << " measured segments\n";
  }
  return mbk::kinetics::builtin_model_with_inertia(bo, mass, segments);
}

int kinetics_command(mbk::cli::arguments args) {
  bool help = false;
  kinetics_request r = parse_request(args, help);
  if (help) return 0;
  std::optional<double> t0, t1;
  if (!r.setup.empty()) {
    const auto s = mbk::io::read_inverse_dynamics_setup(r.setup);
    if (r.model.empty()) r.model = relative_to(r.setup, s.model_file);
    if (r.mot.empty()) r.mot = relative_to(r.setup, s.coordinates_file);
    if (r.grf_setup.empty() && !r.estimated()) r.grf_setup = relative_to(r.setup, s.external_loads_file);
    if (!r.cutoff_given) r.cutoff = s.lowpass_cutoff_frequency_for_coordinates;
    t0 = s.time_start;
    t1 = s.time_end;
  }
  if (r.model.empty()) throw mbk::cli::usage_error("missing --model M.osim|builtin (or a --setup naming one)");
  if (r.mot.empty()) throw mbk::cli::usage_error("missing --mot IK.mot (or a --setup naming one)");

  const mbk::kinematics::model model = r.builtin() ? builtin_subject(r) : mbk::io::read_osim(r.model);
  const Eigen::Vector3d gravity = r.builtin() ? mbk::kinetics::standard_gravity() : mbk::io::read_osim_gravity(r.model);
  const mbk::Storage motion = mbk::io::read_storage(r.mot);
  const mbk::MatXRowMajor<double> q = mbk::kinematics::storage_to_motion(model, motion, false);
  const std::vector<double> times(motion.times().begin(), motion.times().end());
  const std::vector<double> ones(static_cast<std::size_t>(q.cols()), 1.0);
  mbk::kinetics::derivative_options o;
  o.method = r.filter == "opensim"               ? mbk::kinetics::derivative_method::opensim
             : r.filter == "butterworth-spline" ? mbk::kinetics::derivative_method::butterworth_spline
                                                : mbk::kinetics::derivative_method::butterworth_central;
  o.cutoff = r.cutoff;
  const mbk::kinetics::coordinate_trajectories traj(times, q, ones, o);

  std::optional<mbk::kinetics::measured_loads> measured;
  if (!r.grf_setup.empty()) {
    const auto spec = mbk::io::read_external_loads(r.grf_setup);
    if (r.grf.empty()) r.grf = relative_to(r.grf_setup, spec.datafile);
    if (r.grf.empty()) throw mbk::cli::usage_error(r.grf_setup + " names no datafile: give --grf GRF.mot");
    measured.emplace(mbk::io::resolve_external_forces(model, spec, r.grf_setup), mbk::io::read_storage(r.grf), r.grf);
  }
  const std::vector<double> frames =
      traj.frames_between(t0.value_or(times.front()), t1.value_or(times.back()));
  mbk::workload::motion_load_options lo;
  lo.gravity = gravity;
  lo.measured = measured ? &*measured : nullptr;
  lo.estimate_ground_reaction = r.estimated();
  if (r.floor_height != -1e300) lo.contact.floor_height = r.floor_height;
  lo.carried_mass = r.hand_load;
  for (const auto& name : r.load_bodies) {
    const auto b = model.find_body(name);
    if (!b) throw mbk::cli::usage_error("--load-body: no body '" + name + "' in " + r.model);
    lo.carriers.push_back(*b);
  }
  if (!r.report.empty()) {
    lo.lumbar_joint = model.find_joint(r.lumbar_joint);
    if (!lo.lumbar_joint) throw mbk::cli::usage_error("--lumbar-joint: no joint '" + r.lumbar_joint + "' in " + r.model);
  }
  mbk::Storage grf_estimate(estimated_grf_columns(), r.estimated() && !r.grf_out.empty() ? static_cast<index_t>(frames.size()) : 0,
                            false);
  const auto result = mbk::workload::analyse_motion_loads(
      model, traj, frames, lo,
      [&](std::size_t i, const mbk::kinetics::dynamics_workspace<double>& ws, const mbk::kinetics::estimated_ground_reaction* g) {
        if (g && grf_estimate.rows() > 0) record_estimate(grf_estimate, i, frames[i], g->estimate(ws.kinematics));
      });
  if (result.ground)
    std::cerr << "estimated ground reaction: floor at " << result.ground->floor_height() << " m, floor velocity "
              << result.ground->floor_velocity().transpose() << " m/s\n";
  mbk::io::storage_header h;
  h.name = "Inverse Dynamics";
  mbk::io::write_storage(r.out, result.forces, h);
  std::cerr << "wrote " << r.out << " (" << result.forces.rows() << " frames, " << result.forces.columns()
            << " generalised forces)\n";
  if (grf_estimate.rows() > 0) {
    mbk::io::storage_header gh;
    gh.name = "Estimated ground reaction";
    mbk::io::write_storage(r.grf_out, grf_estimate, gh);
    std::cerr << "wrote " << r.grf_out << " (estimated ground reaction per foot)\n";
  }
  if (result.lumbar) {
    const auto rep = mbk::io::lumbar_report_json(
        *result.lumbar, {r.model, r.estimated() ? "estimated" : (measured ? "measured" : "none"), r.mot, r.lumbar_joint});
    mbk::io::write_file_atomically(r.report, rep.dump(2) + "\n");
    const auto peak = result.lumbar->peak();
    std::cerr << "wrote " << r.report << " (peak L5/S1 compression " << peak.load.compression << " N at " << peak.time << " s)\n";
  }
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("kinetics", "inverse dynamics of an IK motion (OpenSim's InverseDynamicsTool), hand loads, L5/S1 load",
                kinetics_command);
