// mbk anthropometry: the 17 measurements, volume and segment masses of a body model.
//
// The command line is issue 9's:
//   mbk anthropometry (--trc IN.trc | --rest-pose) --body procedural|smplx:FILE|makehuman:DIR
//       [--sex m|f] [--age Y] --out anthropometry.json [--mesh fitted.obj]
// plus the procedural body's shape (--stature M, --girth G; --sex also sets its sex parameter),
// the weight model (--weight-model, --density). --rest-pose measures the procedural body, MakeHuman's
// default human (makehuman:DIR, a MakeHuman data folder) or an SMPL-X .npz (smplx:FILE, the user's own
// licensed file) as loaded; --trc works with the procedural body. With --trc the anthropometry frame is chosen (anthropometry/frame_selection.hpp),
// the body is fitted to the BODY_25B keypoints of that frame and of 16 frames spread over the
// trial (one shape, a pose per frame: body/fit_trajectory.hpp), and the chosen frame's posed mesh
// is measured; keypoints fix stature and proportions but not girth, which stays --girth.

#include <filesystem>
#include <iostream>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/anthropometry/frame_selection.hpp"
#include "mbk/body/fit_trajectory.hpp"
#include "mbk/body/keypoint_map.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/io/anthropometry_json.hpp"
#include "mbk/io/makehuman.hpp"
#include "mbk/io/mesh_obj.hpp"
#include "mbk/io/smpl_npz.hpp"
#include "mbk/io/trc.hpp"

namespace {

namespace A = mbk::anthropometry;

struct anthropometry_request {
  std::string trc, body, out, mesh, sex, weight_model = "body_fat";
  bool rest_pose = false;
  double age = std::numeric_limits<double>::quiet_NaN();
  double stature = mbk::body::procedural_reference_stature, girth = 0.0;
  double density = 985.0;
};

anthropometry_request parse_request(mbk::cli::arguments args, bool& help) {
  anthropometry_request r;
  mbk::cli::arg_parser p(
      "anthropometry (--trc IN.trc | --rest-pose) --body procedural|smplx:FILE|makehuman:DIR --out OUT.json [options]",
      "Measure a body model: height, volume, weight, the circumferences (head, neck, chest, waist,\n"
      "wrist, forearm, thigh, calf, ankle; both sides for the limbs), shoulder width, arm and torso\n"
      "lengths, torso and arm weights, and the mass, centre of mass and inertia of every segment.\n"
      "--rest-pose measures the model as loaded (the procedural body with --stature, --girth and\n"
      "--sex; makehuman:DIR MakeHuman's default human; smplx:FILE an SMPL-X .npz at its mean shape).\n"
      "--trc fits the procedural body to the trajectory's BODY_25B keypoints.\n"
      "Weight models: body_fat (the default: Deurenberg + Siri from BMI, sex and age, lung and gut\n"
      "gas removed), paper_eq5 (the paper's Eq. 5 as written), density_only (density x volume).");
  p.option("trc", "IN.trc", "fit the procedural body to this trajectory's BODY_25B keypoints and measure its most\n"
           "upright frame (stature and sex fitted; girth from --girth)", &r.trc);
  p.flag("rest-pose", "measure the model as loaded, without fitting", &r.rest_pose);
  p.option("body", "MODEL", "procedural, smplx:FILE.npz or makehuman:DIR (required)", &r.body);
  p.choice("sex", {"m", "f"}, "subject's sex (weight model; the procedural body's proportions)", &r.sex);
  p.option("age", "YEARS", "subject's age (body_fat weight model; default 30)", &r.age);
  p.option("stature", "M", "procedural body: stature in metres (default 1.70)", &r.stature);
  p.option("girth", "G", "procedural body: relative girth, 0 = population mean (default 0)", &r.girth);
  p.choice("weight-model", {"density_only", "body_fat", "paper_eq5"}, "weight model (default body_fat)",
           &r.weight_model);
  p.option("density", "KG_M3", "body density of density_only and paper_eq5 (default 985)", &r.density);
  p.option("out", "OUT.json", "measurements (required)", &r.out);
  p.option("mesh", "OUT.obj", "also write the measured mesh", &r.mesh);
  help = !p.parse(args);
  if (help) return r;
  if (r.trc.empty() == !r.rest_pose) throw mbk::cli::usage_error("expected exactly one of --trc IN.trc and --rest-pose");
  if (r.body.empty()) throw mbk::cli::usage_error("missing --body procedural|smplx:FILE|makehuman:DIR");
  if (r.out.empty()) throw mbk::cli::usage_error("missing --out OUT.json");
  if (!r.out.ends_with(".json")) throw mbk::cli::usage_error("--out: expected a .json file name, got '" + r.out + "'");
  if (!r.mesh.empty() && !r.mesh.ends_with(".obj"))
    throw mbk::cli::usage_error("--mesh: expected a .obj file name, got '" + r.mesh + "'");
  if (!std::isnan(r.age) && !(r.age >= 0 && r.age < 150)) throw mbk::cli::usage_error("--age: expected years in [0, 150)");
  if (!(r.stature > 0.5 && r.stature < 2.5)) throw mbk::cli::usage_error("--stature: expected metres in (0.5, 2.5)");
  if (!(r.girth > -1)) throw mbk::cli::usage_error("--girth: expected a relative girth > -1");
  if (!(r.density > 0)) throw mbk::cli::usage_error("--density: expected a positive density in kg/m^3");
  const bool file_model = (r.body.starts_with("smplx:") && r.body.size() > 6) ||
                          (r.body.starts_with("makehuman:") && r.body.size() > 10);
  if (r.body != "procedural" && !file_model)
    throw mbk::cli::usage_error("--body: expected procedural, smplx:FILE or makehuman:DIR, got '" + r.body + "'");
  if (file_model && !r.trc.empty())
    throw mbk::cli::usage_error("--trc: fitting to a trajectory is done with the procedural body only (no BODY_25B "
                                "keypoint map for " + r.body.substr(0, r.body.find(':')) + " yet); use --body procedural");
  return r;
}

struct measured_body {
  mbk::body::body_model<double> model;
  A::plan plan;
};

// The body of --body with the plan of its measurement definitions: the procedural body,
// MakeHuman's default human from a data folder, or an SMPL-X .npz (the definitions use the
// method's SMPL-X vertex indices, so the file must have SMPL-X's 10,475 vertices and 55 joints).
measured_body load_body(const std::string& body) {
  if (body == "procedural") {
    auto m = mbk::body::make_procedural_body<double>();
    auto plan = A::make_plan(m);
    return {std::move(m), std::move(plan)};
  }
  if (body.starts_with("makehuman:")) {
    auto m = mbk::io::load_makehuman<double>(std::filesystem::path(body.substr(10)));
    auto plan = A::make_plan(A::makehuman_definitions(), m);
    return {std::move(m), std::move(plan)};
  }
  const std::string file = body.substr(6);
  auto m = mbk::io::load_smpl_npz<double>(std::filesystem::path(file));
  if (m.vertices() != 10475 || m.joints() != 55)
    throw mbk::parse_error(file, 0, "v_template / kintree_table",
                           "expected an SMPL-X model (10475 vertices, 55 joints), got " + std::to_string(m.vertices()) +
                               " vertices and " + std::to_string(m.joints()) + " joints");
  m.name = "smplx";
  auto plan = A::make_plan(A::smplx_definitions(), m);
  return {std::move(m), std::move(plan)};
}

A::weight_model weight_model_of(const std::string& name) {
  if (name == "density_only") return A::weight_model::density_only;
  if (name == "paper_eq5") return A::weight_model::paper_eq5;
  return A::weight_model::body_fat;
}

int anthropometry_command(mbk::cli::arguments args) {
  bool help = false;
  const anthropometry_request r = parse_request(args, help);
  if (help) return 0;
  const auto [model, plan] = load_body(r.body);
  const double sex_parameter = r.sex == "m" ? 1.0 : r.sex == "f" ? -1.0 : 0.0;
  mbk::body::body_parameters<double> parameters(model);
  if (r.body == "procedural") parameters.beta = mbk::body::procedural_beta({r.stature, r.girth, sex_parameter});
  mbk::io::anthropometry_context ctx;
  double to_file_units = 1.0;  // the --mesh is written in the trajectory's units
  double fitted_stature = mbk::missing();  // --trc: the BMI's stature (the posed mesh's height is shorter)
  if (!r.trc.empty()) {
    const mbk::MarkerTrajectory trc = mbk::io::read_trc(r.trc);
    const auto choice = A::select_anthropometry_frame(trc);
    if (choice.status == A::frame_status::no_markers)
      throw mbk::parse_error(r.trc, 4, "marker names", "expected RHip, LHip, RKnee, LKnee, RAnkle, LAnkle, RShoulder "
                                                       "and LShoulder to choose the anthropometry frame");
    if (choice.status != A::frame_status::ok)
      throw mbk::parse_error(r.trc, 0, "keypoints", "no frame has all of the hips, knees, ankles and shoulders");
    const mbk::index_t frame = choice.value.frame;
    const auto fitted = mbk::body::fit_trajectory(model, trc, std::span(mbk::body::body_25b_on_procedural), {},
                                                  mbk::body::spread_frames(trc.frames(), 16, frame));
    const mbk::index_t row = fitted.row_of(frame);
    if (fitted.bindings.size() < 6 || fitted.fit.status == mbk::body::fit_status::no_data ||
        !fitted.fit.frame_fitted[static_cast<std::size_t>(row)])
      throw mbk::parse_error(r.trc, 0, "keypoints", "the body could not be fitted to frame " + std::to_string(frame) +
                                                        " (expected BODY_25B keypoints: RHip, RKnee, ..., Nose)");
    // Keypoints fix stature and proportions, not girth: the girth is the one asked for.
    auto shape = mbk::body::procedural_shape_of(fitted.fit.beta).shape;
    shape.girth = r.girth;
    fitted_stature = shape.stature;
    parameters.beta = mbk::body::procedural_beta(shape);
    parameters.theta = fitted.fit.thetas.row(row).transpose();
    parameters.translation = fitted.fit.translations.row(row).transpose();
    ctx.source = r.trc;
    ctx.frame = frame;
    ctx.fit_rms_m = fitted.rms(row);
    to_file_units = 1.0 / fitted.metres_per_unit;
    std::cerr << "frame " << frame << " of " << r.trc << ": fitted stature " << shape.stature << " m, RMS keypoint distance "
              << ctx.fit_rms_m * 1000 << " mm\n";
  }
  mbk::body::body_workspace<double> ws(model);
  mbk::RowsX3<double> vertices(model.vertices(), 3);
  mbk::body::forward(model, parameters, ws, vertices);

  A::weight_options w;
  w.model = weight_model_of(r.weight_model);
  w.density_kg_m3 = r.density;
  w.subject_sex = r.sex == "m" ? A::sex::male : r.sex == "f" ? A::sex::female : A::sex::unknown;
  w.age_years = r.age;
  w.known_stature_m = fitted_stature;
  A::measure_workspace mws;
  const A::measurements m = A::measure(plan, vertices.rowwise(), model.faces.rowwise(), ws.posed_joints.rowwise(), w, mws);

  ctx.body = model.name;
  ctx.shape_names = model.shape_names;
  ctx.shape_values.assign(parameters.beta.data(), parameters.beta.data() + parameters.beta.size());
  ctx.subject_sex = w.subject_sex;
  if (!r.mesh.empty())
    mbk::io::write_obj(r.mesh, (vertices * to_file_units).eval(), model.faces,
                       r.trc.empty() ? "mbk anthropometry: " + model.name + " body, rest pose"
                                     : "mbk anthropometry: procedural body fitted to " + r.trc);
  mbk::io::write_anthropometry_json(r.out, m, ctx);
  for (const auto& warning : m.warnings) std::cerr << "warning: " << warning << "\n";
  std::cerr << "height " << m.height_m << " m, volume " << m.volume_m3 * 1000 << " L, weight " << m.weight.weight_kg
            << " kg (" << A::to_string(m.weight.model) << "); wrote " << r.out << "\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("anthropometry", "measure a body model: height, volume, weight, circumferences, segment masses",
                anthropometry_command);
