// Levenberg-Marquardt (mbk/optim/levenberg_marquardt.hpp): Rosenbrock's function written as a
// least-squares problem, r = (10 (x2 - x1^2), 1 - x1), from the classic start (-1.2, 1), reaches
// the minimum (1, 1); with the bound x1 <= 0.5 it stops on the bound at the constrained minimum
// (0.5, 0.25).
#include <cstdio>

#include "mbk/optim/levenberg_marquardt.hpp"

struct rosenbrock {
  [[nodiscard]] mbk::index_t parameters() const { return 2; }
  [[nodiscard]] mbk::index_t residuals() const { return 2; }
  bool evaluate(const mbk::VecX<double>& x, mbk::VecX<double>& r, mbk::MatX<double>* J) const {
    r << 10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0];
    if (J) *J << -20.0 * x[0], 10.0, -1.0, 0.0;
    return true;
  }
};

int main() {
  mbk::optim::lm_workspace ws;
  mbk::VecX<double> x(2), xb(2);
  x << -1.2, 1.0;
  xb = x;
  const auto s = mbk::optim::levenberg_marquardt(rosenbrock{}, x, ws);
  const mbk::optim::box_bounds bounds{mbk::Vector2d(-10, -10), mbk::Vector2d(0.5, 10)};
  const auto sb = mbk::optim::levenberg_marquardt(rosenbrock{}, xb, ws, {}, &bounds);
  const double err = (x - mbk::Vector2d(1.0, 1.0)).norm(), err_b = (xb - mbk::Vector2d(0.5, 0.25)).norm();
  std::printf("free: x = (%.9f, %.9f) in %d iterations, cost %.1e\n", x[0], x[1], s.iterations, s.final_cost);
  std::printf("x1 <= 0.5: x = (%.9f, %.9f) in %d iterations\n", xb[0], xb[1], sb.iterations);
  return s.ok() && sb.ok() && err < 1e-8 && err_b < 1e-8 ? 0 : 1;
}
