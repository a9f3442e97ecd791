// mbk nn info / run: inspect an mbk model folder and run its network on a NumPy array (what
// bench/peers/lstm.py times against PyTorch and NumPy).

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>
#include <variant>

#include "args.hpp"
#include "command.hpp"
#include "mbk/io/nn_model.hpp"
#include "mbk/io/npy.hpp"

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// A (steps, features) or (batch, steps, features) array as a sequence batch.
template <class T>
mbk::nn::sequence_batch<T> to_batch(const mbk::any_ndarray& a, const std::string& file, mbk::index_t features) {
  if (a.rank() != 2 && a.rank() != 3)
    throw mbk::parse_error(file, 0, "shape", "expected (steps, features) or (batch, steps, features), found rank " +
                                                 std::to_string(a.rank()));
  if (a.type() != mbk::element_type::float32 && a.type() != mbk::element_type::float64)
    throw mbk::parse_error(file, 0, "descr", "expected float32 or float64 values");
  const auto& s = a.shape();
  const mbk::index_t batch = a.rank() == 3 ? s[0] : 1, steps = s[s.size() - 2], f = s.back();
  if (f != features)
    throw mbk::parse_error(file, 0, "shape",
                           "last axis has " + std::to_string(f) + " features, the network expects " + std::to_string(features));
  mbk::nn::sequence_batch<T> b(batch, steps, features);
  const auto values = a.cast<T>();
  std::copy(values.data().begin(), values.data().end(), b.data().begin());
  return b;
}

template <class T>
int run_network(const std::string& dir, const std::string& in, const std::string& out, int repeat) {
  const auto model = mbk::io::read_sequential<T>(dir);
  const mbk::any_ndarray input = mbk::io::read_npy(in);
  const auto batch = to_batch<T>(input, in, model.input_size());
  mbk::nn::sequence_batch<T> result;
  mbk::nn::sequential_workspace<T> ws;
  double best_cpu = std::numeric_limits<double>::infinity(), best_wall = best_cpu;
  for (int r = 0; r < repeat; ++r) {
    const double c0 = thread_cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    model.predict(batch, result, ws);
    best_wall = std::min(best_wall, std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
    best_cpu = std::min(best_cpu, thread_cpu_seconds() - c0);
  }
  std::vector<mbk::index_t> shape = {result.steps(), result.features()};
  if (input.rank() == 3) shape.insert(shape.begin(), result.batch());
  mbk::io::write_npy(out, mbk::ndarray<T>(shape, std::vector<T>(result.data().begin(), result.data().end())));
  std::fprintf(stderr, "mbk nn run: %ld x %ld steps, best of %d: %.3f ms CPU, %.3f ms wall\n",
               static_cast<long>(batch.batch()), static_cast<long>(batch.steps()), repeat, best_cpu * 1e3, best_wall * 1e3);
  return 0;
}

int nn_run(mbk::cli::arguments args) {
  std::string dir, in, out, precision = "single";
  int repeat = 1;
  mbk::cli::arg_parser p("nn run MODEL_DIR IN.npy OUT.npy [options]",
                         "Run the network of an mbk model folder (docs/model_format.md) on IN.npy, shaped\n"
                         "(steps, features) or (batch, steps, features), and write its output to OUT.npy\n"
                         "(same rank). The best time of --repeat runs goes to stderr.");
  p.positional("MODEL_DIR", "mbk model folder (tools/keras_to_mbk.py writes one)", &dir);
  p.positional("IN.npy", "input features", &in);
  p.positional("OUT.npy", "output (float32 for single precision, float64 for double)", &out);
  p.choice("precision", {"single", "double"}, "arithmetic (default single, as Keras)", &precision);
  p.option("repeat", "N", "run N times and report the best time (default 1)", &repeat);
  if (!p.parse(args)) return 0;
  if (repeat < 1) throw mbk::cli::usage_error("--repeat: expected a positive integer");
  return precision == "single" ? run_network<float>(dir, in, out, repeat) : run_network<double>(dir, in, out, repeat);
}

int nn_info(mbk::cli::arguments args) {
  std::string dir;
  mbk::cli::arg_parser p("nn info MODEL_DIR", "List the layers of an mbk model folder: type, name, sizes, activations.");
  p.positional("MODEL_DIR", "mbk model folder", &dir);
  if (!p.parse(args)) return 0;
  const auto model = mbk::io::read_sequential<double>(dir);
  std::printf("%s: %zu layers, %ld -> %ld features%s\n", dir.c_str(), model.layers().size(),
              static_cast<long>(model.input_size()), static_cast<long>(model.output_size()),
              model.returns_sequences() ? " per step" : " (last step)");
  long parameters = 0;
  for (const auto& layer : model.layers()) {
    std::visit(
        [&](const auto& l) {
          long n = static_cast<long>(l.kernel.size() + l.bias.size());
          std::string acts(mbk::nn::activation_name(l.act));
          if constexpr (requires { l.recurrent_kernel; }) {
            n += static_cast<long>(l.recurrent_kernel.size());
            acts += "/" + std::string(mbk::nn::activation_name(l.recurrent_act));
          }
          if constexpr (requires { l.recurrent_bias; }) n += static_cast<long>(l.recurrent_bias.size());
          parameters += n;
          std::printf("  %-6s %-20s %4ld -> %-4ld %-16s %ld parameters\n", std::string(mbk::nn::layer_kind<double>(layer)).c_str(),
                      l.name.c_str(), static_cast<long>(l.input_size()), static_cast<long>(l.output_size()), acts.c_str(), n);
        },
        layer);
  }
  std::printf("  total %ld parameters\n", parameters);
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("nn info", "list the layers of an mbk model folder", nn_info);
MBK_CLI_COMMAND("nn run", "run an mbk model folder's network on a .npy array", nn_run);
