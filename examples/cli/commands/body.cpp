// mbk body export / fit: body models as meshes, and the built-in body fitted to 3D keypoints.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "mbk/body/fit.hpp"
#include "mbk/body/fit_trajectory.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/makehuman.hpp"
#include "mbk/io/mesh_obj.hpp"
#include "mbk/io/mesh_ply.hpp"
#include "mbk/io/smpl_npz.hpp"
#include "mbk/io/text.hpp"
#include "mbk/io/trc.hpp"

namespace {

namespace fs = std::filesystem;

bool ends_with(const std::string& s, std::string_view suffix) { return s.size() >= suffix.size() && s.ends_with(suffix); }

void write_mesh(const std::string& out, const mbk::RowsX3<double>& v, const mbk::body::face_list& f, const std::string& comment) {
  if (ends_with(out, ".ply"))
    mbk::io::write_ply(out, v, f);
  else
    mbk::io::write_obj(out, v, f, comment);
}

void check_mesh_name(const std::string& out, const char* what) {
  if (!ends_with(out, ".obj") && !ends_with(out, ".ply"))
    throw mbk::cli::usage_error(std::string(what) + ": expected a .obj or .ply file name, got '" + out + "'");
}

int body_export(mbk::cli::arguments args) {
  std::string out, model = "procedural";
  double stature = 1.70, girth = 0.0, sex = 0.0;
  double gender = 0.5, age = 0.5, muscle = 0.5, weight = 0.5, height = 0.5, proportions = 0.5;
  mbk::cli::arg_parser p("body export OUT [options]",
                         "Write a body model's rest mesh (zero pose) with the given shape as OBJ or PLY (by extension).\n"
                         "--model procedural (built in; --stature, --girth, --sex), makehuman (a MakeHuman data folder\n"
                         "given with --data; MakeHuman's macros in [0, 1]) or a SMPL-family .npz file (mean shape).");
  p.positional("OUT", "output mesh (.obj or .ply)", &out);
  p.option("model", "NAME|FILE", "procedural (default), makehuman, or an SMPL-family .npz", &model);
  std::string data;
  p.option("data", "DIR", "MakeHuman data folder (holding 3dobjs/, targets/, rigs/)", &data);
  p.option("stature", "M", "procedural: stature in metres (default 1.70)", &stature);
  p.option("girth", "G", "procedural: relative girth (0 = mean; default 0)", &girth);
  p.option("sex", "S", "procedural: -1 female .. +1 male proportions (default 0)", &sex);
  p.option("gender", "X", "makehuman: 0 female .. 1 male (default 0.5)", &gender);
  p.option("age", "X", "makehuman: 0.5 = 25 years .. 1 = 90 (default 0.5)", &age);
  p.option("muscle", "X", "makehuman: muscularity (default 0.5)", &muscle);
  p.option("weight", "X", "makehuman: weight (default 0.5)", &weight);
  p.option("height", "X", "makehuman: height (default 0.5)", &height);
  p.option("proportions", "X", "makehuman: proportions (default 0.5)", &proportions);
  if (!p.parse(args)) return 0;
  check_mesh_name(out, "OUT");
  mbk::RowsX3<double> v;
  mbk::body::face_list f;
  std::string comment;
  if (model == "procedural") {
    if (!(stature > 0.5 && stature < 2.6)) throw mbk::cli::usage_error("--stature: expected metres in (0.5, 2.6)");
    if (!(girth > -0.6 && girth < 1.5)) throw mbk::cli::usage_error("--girth: expected a value in (-0.6, 1.5)");
    if (!(sex >= -1 && sex <= 1)) throw mbk::cli::usage_error("--sex: expected a value in [-1, 1]");
    const auto m = mbk::body::make_procedural_body<double>();
    mbk::body::body_parameters<double> prm(m);
    prm.beta = mbk::body::procedural_beta({stature, girth, sex});
    mbk::body::body_workspace<double> ws(m);
    v.resize(m.vertices(), 3);
    mbk::body::forward(m, prm, ws, v);
    f = m.faces;
    comment = "mbk procedural body, stature " + mbk::io::format_double(stature) + " m";
  } else if (model == "makehuman") {
    if (data.empty()) throw mbk::cli::usage_error("--model makehuman needs --data DIR");
    const mbk::body::makehuman_macros macros{gender, age, muscle, weight, height, proportions};
    try {
      macros.validate();
    } catch (const mbk::invalid_argument& e) {
      throw mbk::cli::usage_error(e.what());
    }
    mbk::io::makehuman_data d(data);
    const auto m = mbk::io::load_makehuman<double>(d);
    v = mbk::io::makehuman_data::to_body_frame(d.body_in_file_frame(macros)).topRows(m.vertices());
    f = m.faces;
    comment = "MakeHuman hm08 body (CC0), exact macro combination";
  } else if (ends_with(model, ".npz")) {
    const auto m = mbk::io::load_smpl_npz<double>(fs::path(model));
    v = m.template_vertices;
    f = m.faces;
    comment = "mean shape of " + model;
  } else {
    throw mbk::cli::usage_error("--model: expected procedural, makehuman or a .npz file, got '" + model + "'");
  }
  write_mesh(out, v, f, comment);
  std::cerr << "wrote " << out << " (" << v.rows() << " vertices, " << f.rows() << " triangles)\n";
  return 0;
}

int body_fit(mbk::cli::arguments args) {
  std::string in, out, mesh, loss = "huber";
  double scale = 0.05;
  int mesh_frame = 0, bias_draws = 0;
  mbk::cli::arg_parser p("body fit TRC OUT.csv [options]",
                         "Fit the built-in procedural body to the BODY_25B keypoints of a TRC file (Pose2Sim names):\n"
                         "one shape for the whole trial, a pose per frame. OUT.csv has one row per frame: status, RMS\n"
                         "keypoint distance (m), stature, girth, sex, then the translation and 3 axis-angle values per\n"
                         "joint (model frame: x anterior, y left, z up; the TRC's own axes are found by the fit).");
  p.positional("TRC", "3D keypoints (.trc, m or mm)", &in);
  p.positional("OUT.csv", "fitted parameters per frame", &out);
  p.choice("loss", {"huber", "geman-mcclure", "none"}, "robust loss of the keypoint distances (default huber)", &loss);
  p.option("scale", "M", "robust loss scale in metres (default 0.05)", &scale);
  p.option("bias-draws", "N",
           "bootstrap draws of the shape-bias correction (default 0 = off; 4 is enough): random keypoint\n"
           "noise makes the fitted body too tall (+0.9 cm at 1 cm noise) and N more shape fits remove it.\n"
           "It takes every residual for noise: keypoints that sit elsewhere than the model's landmarks\n"
           "(a detector's own conventions) make it over-correct, so use it on keypoints of known quality",
           &bias_draws);
  p.option("mesh", "FILE", "also write the posed mesh of one frame (.obj or .ply)", &mesh);
  p.option("mesh-frame", "N", "frame index (0-based) of --mesh (default 0)", &mesh_frame);
  if (!p.parse(args)) return 0;
  if (!(scale > 0)) throw mbk::cli::usage_error("--scale: expected a positive number of metres");
  if (!mesh.empty()) check_mesh_name(mesh, "--mesh");
  if (mesh_frame < 0) throw mbk::cli::usage_error("--mesh-frame: expected a frame index >= 0");
  if (bias_draws < 0 || bias_draws > 64) throw mbk::cli::usage_error("--bias-draws: expected a count in [0, 64]");

  const mbk::MarkerTrajectory trc = mbk::io::read_trc(in);
  const auto m = mbk::body::make_procedural_body<double>();
  mbk::body::fit_options o;
  o.loss = loss == "none" ? mbk::body::robust_loss::none
           : loss == "huber" ? mbk::body::robust_loss::huber
                             : mbk::body::robust_loss::geman_mcclure;
  o.loss_scale = scale;
  o.shape_bias_draws = bias_draws;
  const auto tf = mbk::body::fit_trajectory(m, trc, std::span(mbk::body::body_25b_on_procedural), o);
  if (tf.bindings.size() < 6)
    throw mbk::parse_error(in, 4, "marker names",
                           "expected BODY_25B keypoint names (RHip, RKnee, ..., Nose); found " +
                               std::to_string(tf.bindings.size()) + " of them");
  const auto& res = tf.fit;
  const double to_m = tf.metres_per_unit;
  if (res.status == mbk::body::fit_status::no_data)
    throw mbk::parse_error(in, 0, "keypoints", "no frame has enough observed keypoints to fit the body");
  const auto shape = mbk::body::procedural_shape_of(res.beta).shape;

  std::string csv = "frame,time,status,rms_m,stature_m,girth,sex,tx,ty,tz";
  for (const auto& j : m.joint_names) csv += "," + j + "_x," + j + "_y," + j + "_z";
  csv += '\n';
  for (mbk::index_t f = 0; f < trc.frames(); ++f) {
    const bool ok = res.frame_fitted[static_cast<std::size_t>(f)];
    csv += std::to_string(trc.first_frame() + f) + ",";
    mbk::io::append_double(csv, trc.times()[static_cast<std::size_t>(f)]);
    csv += ok ? ",ok," : ",failed,";
    mbk::io::append_double(csv, tf.rms(f));
    for (double x : {shape.stature, shape.girth, shape.sex}) {
      csv += ',';
      mbk::io::append_double(csv, x);
    }
    for (int c = 0; c < 3; ++c) {
      csv += ',';
      mbk::io::append_double(csv, res.translations(f, c));
    }
    for (mbk::index_t i = 0; i < res.thetas.cols(); ++i) {
      csv += ',';
      mbk::io::append_double(csv, res.thetas(f, i));
    }
    csv += '\n';
  }
  mbk::io::write_file_atomically(out, csv);
  if (!mesh.empty()) {
    if (mesh_frame >= trc.frames() || !res.frame_fitted[static_cast<std::size_t>(mesh_frame)])
      throw mbk::parse_error(in, 0, "--mesh-frame", "frame " + std::to_string(mesh_frame) + " was not fitted");
    mbk::body::body_parameters<double> prm(m);
    prm.beta = res.beta;
    prm.theta = res.thetas.row(mesh_frame).transpose();
    prm.translation = res.translations.row(mesh_frame).transpose();
    mbk::body::body_workspace<double> ws(m);
    mbk::RowsX3<double> v(m.vertices(), 3);
    mbk::body::forward(m, prm, ws, v);
    write_mesh(mesh, v / to_m, m.faces, "mbk body fit of " + in);
  }
  std::cerr << "fitted " << trc.frames() << " frames of " << in << ": stature " << shape.stature << " m, sex "
            << shape.sex << (res.ok() ? "" : " (some frames failed)");
  if (res.shape_bias.size())
    std::cerr << "; shape-bias correction " << -res.shape_bias[0] * 100 << " cm of stature at "
              << res.noise_sigma * 1000 << " mm keypoint noise (" << res.shape_bias_draws << " draws)";
  std::cerr << "; wrote " << out << "\n";
  return 0;  // frames that could not be fitted are marked 'failed' in OUT.csv
}

}  // namespace

MBK_CLI_COMMAND("body export", "write a body model's mesh (procedural, MakeHuman or SMPL-family .npz) as OBJ/PLY",
                body_export);
MBK_CLI_COMMAND("body fit", "fit the built-in body to the 3D keypoints of a TRC file (shape + pose per frame)", body_fit);
