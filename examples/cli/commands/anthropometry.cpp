// mbk anthropometry: the 17 measurements, volume and segment masses of a body model.
//
// The command line is issue 9's:
//   mbk anthropometry (--trc IN.trc | --rest-pose) --body procedural|smplx:FILE|makehuman:DIR
//       [--sex m|f] [--age Y] --out anthropometry.json [--mesh fitted.obj]
// plus the procedural body's shape (--stature M, --girth G; --sex also sets its sex parameter),
// the weight model (--weight-model, --density). What works today: --rest-pose on the procedural
// body. The SMPL-X and MakeHuman loaders and the fit to a trajectory belong to the body-model
// issue and are refused with a usage error naming what is missing, rather than approximated.

#include <iostream>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/io/anthropometry_json.hpp"
#include "mbk/io/mesh_obj.hpp"

namespace {

namespace A = mbk::anthropometry;

struct anthropometry_request {
  std::string trc, body, out, mesh, sex, weight_model = "density_only";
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
      "--sex). Weight models: density_only (density x volume, the default), body_fat (Deurenberg +\n"
      "Siri from BMI, sex and age, lung and gut gas removed), paper_eq5 (the paper's Eq. 5 as written).");
  p.option("trc", "IN.trc", "measure on the best frame of this trajectory (needs body fitting)", &r.trc);
  p.flag("rest-pose", "measure the model as loaded, without fitting", &r.rest_pose);
  p.option("body", "MODEL", "procedural, smplx:FILE.npz or makehuman:DIR (required)", &r.body);
  p.choice("sex", {"m", "f"}, "subject's sex (weight model; the procedural body's proportions)", &r.sex);
  p.option("age", "YEARS", "subject's age (body_fat weight model; default 30)", &r.age);
  p.option("stature", "M", "procedural body: stature in metres (default 1.70)", &r.stature);
  p.option("girth", "G", "procedural body: relative girth, 0 = population mean (default 0)", &r.girth);
  p.choice("weight-model", {"density_only", "body_fat", "paper_eq5"}, "weight model (default density_only)",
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
  if (r.body.starts_with("smplx:") || r.body.starts_with("makehuman:"))
    throw mbk::cli::usage_error("--body " + r.body + ": this body-model loader is not in mbk yet (body-model issue); "
                                "use --body procedural");
  if (r.body != "procedural")
    throw mbk::cli::usage_error("--body: expected procedural, smplx:FILE or makehuman:DIR, got '" + r.body + "'");
  if (!r.trc.empty())
    throw mbk::cli::usage_error("--trc: fitting the body to a trajectory is not in mbk yet (body-model issue); "
                                "use --rest-pose");
  return r;
}

A::weight_model weight_model_of(const std::string& name) {
  if (name == "body_fat") return A::weight_model::body_fat;
  if (name == "paper_eq5") return A::weight_model::paper_eq5;
  return A::weight_model::density_only;
}

int anthropometry_command(mbk::cli::arguments args) {
  bool help = false;
  const anthropometry_request r = parse_request(args, help);
  if (help) return 0;
  const auto model = mbk::body::make_procedural_body<double>();
  const A::plan plan = A::make_plan(model);
  const double sex_parameter = r.sex == "m" ? 1.0 : r.sex == "f" ? -1.0 : 0.0;
  mbk::body::body_parameters<double> parameters(model);
  parameters.beta = mbk::body::procedural_beta({r.stature, r.girth, sex_parameter});
  mbk::body::body_workspace<double> ws(model);
  mbk::RowsX3<double> vertices(model.vertices(), 3);
  mbk::body::forward(model, parameters, ws, vertices);

  A::weight_options w;
  w.model = weight_model_of(r.weight_model);
  w.density_kg_m3 = r.density;
  w.subject_sex = r.sex == "m" ? A::sex::male : r.sex == "f" ? A::sex::female : A::sex::unknown;
  w.age_years = r.age;
  A::measure_workspace mws;
  const A::measurements m = A::measure(plan, vertices.rowwise(), model.faces.rowwise(), ws.posed_joints.rowwise(), w, mws);

  mbk::io::anthropometry_context ctx;
  ctx.body = model.name;
  ctx.shape_names = model.shape_names;
  ctx.shape_values.assign(parameters.beta.data(), parameters.beta.data() + parameters.beta.size());
  ctx.subject_sex = w.subject_sex;
  if (!r.mesh.empty()) mbk::io::write_obj(r.mesh, vertices, model.faces, "mbk anthropometry: procedural body, rest pose");
  mbk::io::write_anthropometry_json(r.out, m, ctx);
  for (const auto& warning : m.warnings) std::cerr << "warning: " << warning << "\n";
  std::cerr << "height " << m.height_m << " m, volume " << m.volume_m3 * 1000 << " L, weight " << m.weight.weight_kg
            << " kg (" << A::to_string(m.weight.model) << "); wrote " << r.out << "\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("anthropometry", "measure a body model: height, volume, weight, circumferences, segment masses",
                anthropometry_command);
