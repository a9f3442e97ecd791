#pragma once
// Marker augmenter folders (docs/model_format.md): an mbk model folder (model.json + weights,
// io/nn_model.hpp) plus augmenter.json, which says which keypoints the network reads, which
// markers it predicts and how positions are normalised (augment/marker_augmenter.hpp), and the
// optional normalisation files it names (OpenCap's mean.npy / std.npy).

#include <concepts>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/augment/marker_augmenter.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/ndarray.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/json.hpp"
#include "mbk/io/nn_model.hpp"
#include "mbk/io/npy.hpp"

namespace mbk::io {

namespace detail::augmenter_file {

/// A normalisation vector: a float .npy of shape (features,), named by `key` of `fields`.
inline Eigen::VectorXd read_vector(const std::filesystem::path& dir, const json_fields& fields, std::string_view key,
                                   index_t features) {
  const std::filesystem::path file = nn_model::weight_path(dir, fields, key);
  if (!std::filesystem::exists(file)) fields.fail(key, "file " + file.string() + " does not exist");
  const any_ndarray a = read_npy(file);
  if (a.type() != element_type::float32 && a.type() != element_type::float64)
    throw parse_error(file.string(), 0, "descr", "expected float32 or float64 values, found " + std::string(to_string(a.type())));
  if (a.shape() != std::vector<index_t>{features})
    throw parse_error(file.string(), 0, "shape",
                      "expected " + nn_model::shape_text({features}) + " (one value per input feature of the network), found " +
                          nn_model::shape_text(a.shape()));
  return a.cast<double>().vector();
}

}  // namespace detail::augmenter_file

/// Loads a marker augmenter folder: the network (read_sequential<T>) and augmenter.json.
/// Throws parse_error / io_error naming the file and what was expected.
template <std::floating_point T>
[[nodiscard]] augment::marker_augmenter<T> read_marker_augmenter(const std::filesystem::path& dir) {
  namespace d = detail::augmenter_file;
  nn::sequential<T> network = read_sequential<T>(dir);
  const std::filesystem::path file = dir / "augmenter.json";
  if (!std::filesystem::exists(file))
    throw io_error(file.string() + ": missing (a model folder used as a marker augmenter needs augmenter.json; "
                                   "tools/keras_to_mbk.py writes it)");
  const nlohmann::json doc = read_json(file);
  const json_fields root(doc, file.string());
  augment::augmenter_io io;
  io.input_markers = root.strings("input_markers");
  io.output_markers = root.strings("output_markers");
  const json_fields ref = root.object("reference_marker");
  io.reference_name = ref.string("name");
  io.reference_of = ref.strings("mean_of");
  io.extra_features.clear();
  const auto extra = root.strings("extra_features");
  for (std::size_t i = 0; i < extra.size(); ++i) {
    const auto f = augment::feature_from_name(extra[i]);
    if (!f) root.fail("extra_features[" + std::to_string(i) + "]", "unknown feature '" + extra[i] + "'; expected height or mass");
    io.extra_features.push_back(*f);
  }
  if (root.has("position_scale")) {
    const std::string s = root.string("position_scale");
    const auto scale = augment::scale_from_name(s);
    if (!scale) root.fail("position_scale", "unknown scale '" + s + "'; expected height or none");
    io.scale = *scale;
  }
  const index_t features = network.input_size();
  if (root.has("input_mean")) io.input_mean = d::read_vector(dir, root, "input_mean", features);
  if (root.has("input_std")) io.input_std = d::read_vector(dir, root, "input_std", features);
  try {
    return augment::marker_augmenter<T>(std::move(network), std::move(io));
  } catch (const invalid_argument& e) {
    throw parse_error(file.string(), 0, "", e.what());
  }
}

/// Writes `model` as a marker augmenter folder: write_sequential, augmenter.json and, when
/// present, input_mean.npy / input_std.npy (float64).
template <std::floating_point T>
void write_marker_augmenter(const std::filesystem::path& dir, const augment::marker_augmenter<T>& model) {
  write_sequential(dir, model.network());
  const auto& io = model.io();
  nlohmann::json doc;
  doc["input_markers"] = io.input_markers;
  doc["reference_marker"] = {{"name", io.reference_name}, {"mean_of", io.reference_of}};
  std::vector<std::string> extra;
  for (auto f : io.extra_features) extra.emplace_back(augment::feature_name(f));
  doc["extra_features"] = extra;
  doc["position_scale"] = std::string(augment::scale_name(io.scale));
  doc["output_markers"] = io.output_markers;
  const auto save = [&](const char* key, const Eigen::VectorXd& v) {
    if (v.size() == 0) return;
    const std::string name = std::string(key) + ".npy";
    write_npy(dir / name, ndarray<double>({v.size()}, std::vector<double>(v.data(), v.data() + v.size())));
    doc[key] = name;
  };
  save("input_mean", io.input_mean);
  save("input_std", io.input_std);
  write_file_atomically(dir / "augmenter.json", doc.dump(2) + "\n");
}

}  // namespace mbk::io
