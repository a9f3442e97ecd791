#pragma once
// An independent scalar reference for the mbk::nn layers: plain loops over std::vector<double>,
// one explicit sum per gate value, written from the Keras equations (not from mbk's code), plus
// random layers for the property tests.

#include <cmath>
#include <random>
#include <vector>

#include "mbk/nn/sequential.hpp"

namespace mbk::test::nnref {

using vec = std::vector<double>;
using seq = std::vector<vec>;  // steps x features

inline double activate(nn::activation a, double x) {
  switch (a) {
    case nn::activation::linear: return x;
    case nn::activation::relu: return x > 0 ? x : 0.0;
    case nn::activation::tanh: return std::tanh(x);
    case nn::activation::sigmoid: return 1.0 / (1.0 + std::exp(-x));
    case nn::activation::hard_sigmoid: return std::fmin(1.0, std::fmax(0.0, 0.2 * x + 0.5));
  }
  return NAN;
}

/// Weight w(r, c) of an Eigen matrix as double.
template <class M>
double at(const M& m, index_t r, index_t c) {
  return static_cast<double>(m(r, c));
}

/// Keras LSTM on one sequence: z_j = b_j + sum_k x_k W_kj + sum_k h_k U_kj, blocks i f c o.
template <class T>
seq lstm(const nn::lstm<T>& l, const seq& xs, vec h = {}, vec c = {}) {
  const index_t u = l.units(), n = l.input_size();
  if (h.empty()) h.assign(static_cast<std::size_t>(u), 0.0);
  if (c.empty()) c.assign(static_cast<std::size_t>(u), 0.0);
  seq out;
  for (const vec& x : xs) {
    vec z(static_cast<std::size_t>(4 * u));
    for (index_t j = 0; j < 4 * u; ++j) {
      double s = at(l.bias, 0, j);
      for (index_t k = 0; k < n; ++k) s += x[static_cast<std::size_t>(k)] * at(l.kernel, k, j);
      for (index_t k = 0; k < u; ++k) s += h[static_cast<std::size_t>(k)] * at(l.recurrent_kernel, k, j);
      z[static_cast<std::size_t>(j)] = s;
    }
    for (index_t j = 0; j < u; ++j) {
      const auto J = static_cast<std::size_t>(j), U = static_cast<std::size_t>(u);
      const double i = activate(l.recurrent_act, z[J]);
      const double f = activate(l.recurrent_act, z[U + J]);
      const double g = activate(l.act, z[2 * U + J]);
      const double o = activate(l.recurrent_act, z[3 * U + J]);
      c[J] = f * c[J] + i * g;
      h[J] = o * activate(l.act, c[J]);
    }
    if (l.return_sequences) out.push_back(h);
  }
  if (!l.return_sequences) out.push_back(h);
  return out;
}

/// Keras GRU (reset_after = True) on one sequence, blocks z r h.
template <class T>
seq gru(const nn::gru<T>& l, const seq& xs, vec h = {}) {
  const index_t u = l.units(), n = l.input_size();
  if (h.empty()) h.assign(static_cast<std::size_t>(u), 0.0);
  seq out;
  for (const vec& x : xs) {
    vec xp(static_cast<std::size_t>(3 * u)), hp(static_cast<std::size_t>(3 * u));
    for (index_t j = 0; j < 3 * u; ++j) {
      double a = at(l.bias, 0, j), b = at(l.recurrent_bias, 0, j);
      for (index_t k = 0; k < n; ++k) a += x[static_cast<std::size_t>(k)] * at(l.kernel, k, j);
      for (index_t k = 0; k < u; ++k) b += h[static_cast<std::size_t>(k)] * at(l.recurrent_kernel, k, j);
      xp[static_cast<std::size_t>(j)] = a;
      hp[static_cast<std::size_t>(j)] = b;
    }
    vec next(static_cast<std::size_t>(u));
    for (index_t j = 0; j < u; ++j) {
      const auto J = static_cast<std::size_t>(j), U = static_cast<std::size_t>(u);
      const double z = activate(l.recurrent_act, xp[J] + hp[J]);
      const double r = activate(l.recurrent_act, xp[U + J] + hp[U + J]);
      const double cand = activate(l.act, xp[2 * U + J] + r * hp[2 * U + J]);
      next[J] = z * h[J] + (1 - z) * cand;
    }
    h = next;
    if (l.return_sequences) out.push_back(h);
  }
  if (!l.return_sequences) out.push_back(h);
  return out;
}

/// Keras Dense on every step.
template <class T>
seq dense(const nn::dense<T>& l, const seq& xs) {
  seq out;
  for (const vec& x : xs) {
    vec y(static_cast<std::size_t>(l.units()));
    for (index_t j = 0; j < l.units(); ++j) {
      double s = at(l.bias, 0, j);
      for (index_t k = 0; k < l.input_size(); ++k) s += x[static_cast<std::size_t>(k)] * at(l.kernel, k, j);
      y[static_cast<std::size_t>(j)] = activate(l.act, s);
    }
    out.push_back(y);
  }
  return out;
}

/// Every layer of a model in turn, on one sequence.
template <class T>
seq model(const nn::sequential<T>& m, seq xs) {
  for (const auto& l : m.layers()) {
    if (const auto* d = std::get_if<nn::dense<T>>(&l)) xs = dense(*d, xs);
    else if (const auto* s = std::get_if<nn::lstm<T>>(&l)) xs = lstm(*s, xs);
    else xs = gru(std::get<nn::gru<T>>(l), xs);
  }
  return xs;
}

// ---- conversions and random data ---------------------------------------------------------

template <class T>
seq sequence_of(const nn::sequence_batch<T>& b, index_t i) {
  seq s(static_cast<std::size_t>(b.steps()), vec(static_cast<std::size_t>(b.features())));
  for (index_t t = 0; t < b.steps(); ++t)
    for (index_t f = 0; f < b.features(); ++f) s[static_cast<std::size_t>(t)][static_cast<std::size_t>(f)] = b(i, t, f);
  return s;
}

/// Largest |a - b| over two sequences of equal shape (infinity when the shapes differ).
inline double max_abs_diff(const seq& a, const seq& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0;
  for (std::size_t t = 0; t < a.size(); ++t) {
    if (a[t].size() != b[t].size()) return INFINITY;
    for (std::size_t f = 0; f < a[t].size(); ++f) m = std::fmax(m, std::fabs(a[t][f] - b[t][f]));
  }
  return m;
}

template <class T>
nn::row_matrix<T> random_matrix(std::mt19937& rng, index_t rows, index_t cols, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  nn::row_matrix<T> m(rows, cols);
  for (index_t r = 0; r < rows; ++r)
    for (index_t c = 0; c < cols; ++c) m(r, c) = static_cast<T>(d(rng));
  return m;
}

template <class T>
nn::sequence_batch<T> random_batch(std::mt19937& rng, index_t batch, index_t steps, index_t features, double scale = 1.0) {
  nn::sequence_batch<T> b(batch, steps, features);
  std::uniform_real_distribution<double> d(-scale, scale);
  for (T& v : b.data()) v = static_cast<T>(d(rng));
  return b;
}

inline nn::activation random_activation(std::mt19937& rng, bool bounded) {
  // Unbounded activations (linear, relu) only where they cannot blow the state up.
  const nn::activation bounded_set[] = {nn::activation::tanh, nn::activation::sigmoid, nn::activation::hard_sigmoid};
  const nn::activation all[] = {nn::activation::linear, nn::activation::relu, nn::activation::tanh,
                                nn::activation::sigmoid, nn::activation::hard_sigmoid};
  if (bounded) return bounded_set[std::uniform_int_distribution<int>(0, 2)(rng)];
  return all[std::uniform_int_distribution<int>(0, 4)(rng)];
}

/// Weights uniform in +-1/sqrt(fan-in) (Glorot-like scale, as trained models have).
template <class T>
nn::lstm<T> random_lstm(std::mt19937& rng, index_t inputs, index_t units, bool return_sequences, bool random_acts) {
  nn::lstm<T> l;
  l.name = "lstm_test";
  const double s = 1.0 / std::sqrt(static_cast<double>(inputs + units));
  l.kernel = random_matrix<T>(rng, inputs, 4 * units, 2 * s);
  l.recurrent_kernel = random_matrix<T>(rng, units, 4 * units, 2 * s);
  l.bias = random_matrix<T>(rng, 1, 4 * units, 0.5);
  if (random_acts) {
    l.act = random_activation(rng, true);
    l.recurrent_act = random_activation(rng, true);
  }
  l.return_sequences = return_sequences;
  return l;
}

template <class T>
nn::gru<T> random_gru(std::mt19937& rng, index_t inputs, index_t units, bool return_sequences, bool random_acts) {
  nn::gru<T> l;
  l.name = "gru_test";
  const double s = 1.0 / std::sqrt(static_cast<double>(inputs + units));
  l.kernel = random_matrix<T>(rng, inputs, 3 * units, 2 * s);
  l.recurrent_kernel = random_matrix<T>(rng, units, 3 * units, 2 * s);
  l.bias = random_matrix<T>(rng, 1, 3 * units, 0.5);
  l.recurrent_bias = random_matrix<T>(rng, 1, 3 * units, 0.5);
  if (random_acts) {
    l.act = random_activation(rng, true);
    l.recurrent_act = random_activation(rng, true);
  }
  l.return_sequences = return_sequences;
  return l;
}

template <class T>
nn::dense<T> random_dense(std::mt19937& rng, index_t inputs, index_t units, bool random_act) {
  nn::dense<T> l;
  l.name = "dense_test";
  l.kernel = random_matrix<T>(rng, inputs, units, 1.0 / std::sqrt(static_cast<double>(inputs)));
  l.bias = random_matrix<T>(rng, 1, units, 0.5);
  if (random_act) l.act = random_activation(rng, false);
  return l;
}

}  // namespace mbk::test::nnref
