#pragma once
// mbk model folders (docs/model_format.md): a network as model.json (layers, sizes, activations,
// weight file names) plus one .npy file per weight, in Keras's layout. read_sequential loads one
// into an mbk::nn::sequential<T>; write_sequential writes one. tools/keras_to_mbk.py converts a
// Keras model folder to this format.
//
// Every mismatch is a parse_error naming the file (model.json and its JSON path, or the .npy file)
// and what was expected: an unknown layer type or activation, a missing weight file, a weight of
// the wrong shape or element type.

#include <algorithm>
#include <cctype>
#include <concepts>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/core/error.hpp"
#include "mbk/core/ndarray.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/json.hpp"
#include "mbk/io/npy.hpp"
#include "mbk/nn/sequential.hpp"

namespace mbk::io {

/// The "format" value of an mbk model.json and the newest format_version this reader knows.
inline constexpr std::string_view model_format_name = "mbk-sequential";
inline constexpr index_t model_format_version = 1;

namespace detail::nn_model {

/// Keeps weight file names inside the model folder: relative, no "..", no empty name.
inline std::filesystem::path weight_path(const std::filesystem::path& dir, const json_fields& weights, std::string_view key) {
  const std::string name = weights.string(key);
  const std::filesystem::path rel(name);
  bool escapes = name.empty() || rel.is_absolute();
  for (const auto& part : rel) escapes = escapes || part == "..";
  if (escapes) weights.fail(key, "expected a file name inside the model folder, found '" + name + "'");
  return dir / rel;
}

inline std::string shape_text(const std::vector<index_t>& s) {
  std::string out = "(";
  for (std::size_t i = 0; i < s.size(); ++i) out.append(i ? ", " : "").append(std::to_string(s[i]));
  return out + (s.size() == 1 ? ",)" : ")");
}

/// Reads weight `key` of a layer: a float32 / float64 .npy of exactly `shape`, converted to T.
template <std::floating_point T>
ndarray<T> read_weight(const std::filesystem::path& dir, const json_fields& weights, std::string_view key,
                       const std::vector<index_t>& shape, const std::string& meaning) {
  const std::filesystem::path file = weight_path(dir, weights, key);
  if (!std::filesystem::exists(file))
    weights.fail(key, "weight file " + file.string() + " does not exist");
  const any_ndarray a = read_npy(file);
  if (a.type() != element_type::float32 && a.type() != element_type::float64)
    throw parse_error(file.string(), 0, "descr",
                      "expected float32 or float64 weights, found " + std::string(to_string(a.type())));
  if (a.shape() != shape)
    throw parse_error(file.string(), 0, "shape",
                      "expected " + shape_text(shape) + " for " + weights.path_of(key) + " (" + meaning + "), found " +
                          shape_text(a.shape()));
  return a.cast<T>();
}

template <std::floating_point T>
nn::row_matrix<T> as_matrix(const ndarray<T>& a) {
  return a.matrix();
}
template <std::floating_point T>
nn::row_vector<T> as_row(const ndarray<T>& a) {
  return a.vector().transpose();
}

inline nn::activation activation_of(const json_fields& layer, std::string_view key, nn::activation fallback) {
  if (!layer.has(key)) return fallback;
  const std::string name = layer.string(key);
  const auto a = nn::activation_from_name(name);
  if (!a) layer.fail(key, "unknown activation '" + name + "'; expected one of " + nn::activation_names());
  return *a;
}

/// Reads the layer at `layer`, whose input width is `inputs`.
template <std::floating_point T>
nn::layer<T> read_layer(const std::filesystem::path& dir, const json_fields& layer, index_t inputs) {
  const std::string type = layer.string("type");
  const std::string name = layer.optional_string("name").value_or("");
  const index_t units = layer.integer("units", 1, 1 << 24);
  const json_fields w = layer.object("weights");
  if (type == "dense") {
    nn::dense<T> d;
    d.name = name;
    d.act = activation_of(layer, "activation", nn::activation::linear);
    d.time_distributed = layer.boolean("time_distributed", false);
    d.kernel = as_matrix(read_weight<T>(dir, w, "kernel", {inputs, units}, "inputs x units"));
    d.bias = as_row(read_weight<T>(dir, w, "bias", {units}, "units"));
    return d;
  }
  if (type == "lstm" || type == "gru") {
    const index_t gates = type == "lstm" ? 4 : 3;
    const std::string g = type == "lstm" ? "4" : "3";
    auto fill = [&](auto& l) {
      l.name = name;
      l.act = activation_of(layer, "activation", nn::activation::tanh);
      l.recurrent_act = activation_of(layer, "recurrent_activation", nn::activation::sigmoid);
      l.return_sequences = layer.boolean("return_sequences");
      l.kernel = as_matrix(read_weight<T>(dir, w, "kernel", {inputs, gates * units}, "inputs x " + g + " units"));
      l.recurrent_kernel =
          as_matrix(read_weight<T>(dir, w, "recurrent_kernel", {units, gates * units}, "units x " + g + " units"));
      l.bias = as_row(read_weight<T>(dir, w, "bias", {gates * units}, g + " units"));
    };
    if (type == "lstm") {
      nn::lstm<T> l;
      fill(l);
      return l;
    }
    nn::gru<T> l;
    fill(l);
    l.recurrent_bias = as_row(read_weight<T>(dir, w, "recurrent_bias", {gates * units}, "3 units"));
    return l;
  }
  layer.fail("type", "unknown layer type '" + type + "'; expected lstm, gru or dense");
}

/// File-name-safe version of a layer name ([A-Za-z0-9_.-], others replaced by '_').
inline std::string file_stem(std::string name, std::size_t index) {
  if (name.empty()) name = "layer" + std::to_string(index);
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  return name;
}

}  // namespace detail::nn_model

/// Loads the network of an mbk model folder (`dir`/model.json and its .npy weights), converting
/// the weights to T. Throws parse_error / io_error naming the file and what was expected.
template <std::floating_point T>
[[nodiscard]] nn::sequential<T> read_sequential(const std::filesystem::path& dir) {
  namespace d = detail::nn_model;
  const std::filesystem::path file = dir / "model.json";
  if (!std::filesystem::is_directory(dir)) throw io_error(dir.string() + ": not a folder (expected an mbk model folder)");
  if (!std::filesystem::exists(file)) throw io_error(file.string() + ": missing (expected an mbk model folder's model.json)");
  const nlohmann::json doc = read_json(file);
  const json_fields root(doc, file.string());
  if (const std::string f = root.string("format"); f != model_format_name)
    root.fail("format", "expected \"" + std::string(model_format_name) + "\", found \"" + f + "\"");
  (void)root.integer("format_version", 1, model_format_version);  // checked, not needed further
  const index_t input_size = root.integer("input_size", 1, 1 << 24);
  const json_fields layers = root.array("layers");
  if (layers.size() == 0) root.fail("layers", "expected at least one layer");
  std::vector<nn::layer<T>> out;
  index_t width = input_size;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    out.push_back(d::read_layer<T>(dir, layers.element(i), width));
    width = std::visit([](const auto& l) { return l.output_size(); }, out.back());
  }
  try {
    return nn::sequential<T>(input_size, std::move(out));
  } catch (const invalid_argument& e) {  // e.g. an LSTM after return_sequences = false
    throw parse_error(file.string(), 0, "layers", e.what());
  }
}

/// Writes `model` as an mbk model folder (created if needed): model.json and one .npy per weight
/// (element type T), named <layer name>.<weight>.npy. Every file is written atomically.
template <std::floating_point T>
void write_sequential(const std::filesystem::path& dir, const nn::sequential<T>& model) {
  namespace d = detail::nn_model;
  std::filesystem::create_directories(dir);
  nlohmann::json layers = nlohmann::json::array();
  std::set<std::string> stems;
  for (std::size_t i = 0; i < model.layers().size(); ++i) {
    nlohmann::json j;
    std::string stem = d::file_stem(std::visit([](const auto& l) { return l.name; }, model.layers()[i]), i);
    if (!stems.insert(stem).second) stem += "_" + std::to_string(i);
    const auto save = [&](const std::string& weight, const auto& m) {
      const std::string name = stem + "." + weight + ".npy";
      using M = std::decay_t<decltype(m)>;
      const ndarray<T> a = M::RowsAtCompileTime == 1
                               ? ndarray<T>({m.cols()}, std::vector<T>(m.data(), m.data() + m.size()))
                               : ndarray<T>::from_matrix(m);
      write_npy(dir / name, a);
      j["weights"][weight] = name;
    };
    std::visit(
        [&](const auto& l) {
          using L = std::decay_t<decltype(l)>;
          j["type"] = std::string(nn::layer_kind<T>(model.layers()[i]));
          if (!l.name.empty()) j["name"] = l.name;
          j["units"] = l.output_size();
          j["activation"] = std::string(nn::activation_name(l.act));
          save("kernel", l.kernel);
          save("bias", l.bias);
          if constexpr (std::is_same_v<L, nn::dense<T>>) {
            j["time_distributed"] = l.time_distributed;
          } else {
            j["recurrent_activation"] = std::string(nn::activation_name(l.recurrent_act));
            j["return_sequences"] = l.return_sequences;
            save("recurrent_kernel", l.recurrent_kernel);
            if constexpr (std::is_same_v<L, nn::gru<T>>) save("recurrent_bias", l.recurrent_bias);
          }
        },
        model.layers()[i]);
    layers.push_back(std::move(j));
  }
  nlohmann::json doc;
  doc["format"] = std::string(model_format_name);
  doc["format_version"] = model_format_version;
  doc["input_size"] = model.input_size();
  doc["layers"] = std::move(layers);
  write_file_atomically(dir / "model.json", doc.dump(2) + "\n");
}

}  // namespace mbk::io
