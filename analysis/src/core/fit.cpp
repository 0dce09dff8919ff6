#include "granular_analysis/core/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace granular_analysis {

LineFit fit_line(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2)
    throw std::invalid_argument("fit_line: need two or more (x, y) pairs");
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd design(n, 2);
  design.col(0).setOnes();
  design.col(1) = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  const Eigen::Map<const Eigen::VectorXd> rhs(y.data(), n);
  // QR rather than normal equations: lags in time units can be large (1e4) next to the unit
  // column, and the normal matrix would square that conditioning.
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < 2) throw std::invalid_argument("fit_line: x values are all equal");
  const Eigen::Vector2d coefficients = qr.solve(rhs);
  return {coefficients(0), coefficients(1)};
}

PowerLawFit fit_power_law(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_power_law: x and y sizes differ");
  std::vector<double> log_x(x.size());
  std::vector<double> log_y(y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0))
      throw std::invalid_argument("fit_power_law: x and y must be positive");
    log_x[i] = std::log(x[i]);
    log_y[i] = std::log(y[i]);
  }
  const LineFit line = fit_line(log_x, log_y);
  return {std::exp(line.intercept), line.slope};
}

double fit_through_origin(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.empty())
    throw std::invalid_argument("fit_through_origin: need one or more (x, y) pairs");
  double xy = 0.0, xx = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    xy += x[i] * y[i];
    xx += x[i] * x[i];
  }
  if (!(xx > 0.0)) throw std::invalid_argument("fit_through_origin: x values are all zero");
  return xy / xx;
}

MsdFit fit_msd(std::span<const double> lag_times, std::span<const double> msd,
               const std::vector<std::vector<double>>& block_msd, bool diagonal) {
  MsdFit result;
  result.D = fit_through_origin(lag_times, msd) / 2.0;
  const LineFit line = fit_line(lag_times, msd);
  result.D_intercept_form = line.slope / 2.0;
  result.intercept = line.intercept;
  if (diagonal) result.alpha = fit_power_law(lag_times, msd).exponent;
  for (const std::vector<double>& block : block_msd) {
    result.D_blocks.push_back(fit_through_origin(lag_times, block) / 2.0);
    result.D_intercept_form_blocks.push_back(fit_line(lag_times, block).slope / 2.0);
    if (diagonal && std::ranges::all_of(block, [](double v) { return v > 0.0; }))
      result.alpha_blocks.push_back(fit_power_law(lag_times, block).exponent);
  }
  return result;
}

}  // namespace granular_analysis
