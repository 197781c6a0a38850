#include "model/rstdal.hpp"

#include <cmath>

namespace digfleet::perception::model {

double rstdal_margin(double rho_m, double xi_px, const MarginParameters& p) {
  const double ratio = rho_m / p.rho0_m;
  const double q = 1.0 - 1.0 / (1.0 + ratio * ratio);
  return p.gamma1 * (1.0 - std::exp(-p.mu * rho_m)) + p.gamma2 * q +
         p.gamma3 * (1.0 - std::exp(-p.lambda * xi_px));
}

RstdalLossImpl::RstdalLossImpl(MarginParameters initial, double scale, bool learnable)
    : initial_(initial), scale_(scale) {
  log_mu_ = register_parameter("log_mu", torch::full({1}, std::log(initial.mu)), learnable);
  log_rho0_ = register_parameter("log_rho0", torch::full({1}, std::log(initial.rho0_m)), learnable);
  log_lambda_ =
      register_parameter("log_lambda", torch::full({1}, std::log(initial.lambda)), learnable);
}

torch::Tensor RstdalLossImpl::margin(const torch::Tensor& rho_m, const torch::Tensor& xi_px) const {
  const auto mu = torch::exp(log_mu_);
  const auto rho0 = torch::exp(log_rho0_);
  const auto lambda = torch::exp(log_lambda_);
  const auto ratio = rho_m / rho0;
  const auto q = 1.0 - 1.0 / (1.0 + ratio * ratio);
  return initial_.gamma1 * (1.0 - torch::exp(-mu * rho_m)) + initial_.gamma2 * q +
         initial_.gamma3 * (1.0 - torch::exp(-lambda * xi_px));
}

torch::Tensor RstdalLossImpl::forward(const torch::Tensor& cosine, const torch::Tensor& labels,
                                      const torch::Tensor& rho_m, const torch::Tensor& xi_px,
                                      double margin_weight) {
  // Eq. 6 is the softmax cross-entropy of s cos with the target's cosine lowered by M.
  const auto m = margin(rho_m, xi_px) * margin_weight;
  const auto target = torch::one_hot(labels, cosine.size(1)).to(cosine.dtype());
  return torch::nn::functional::cross_entropy(scale_ * (cosine - target * m.unsqueeze(1)), labels);
}

MarginParameters RstdalLossImpl::current() const {
  MarginParameters p = initial_;
  p.mu = std::exp(log_mu_.item<double>());
  p.rho0_m = std::exp(log_rho0_.item<double>());
  p.lambda = std::exp(log_lambda_.item<double>());
  return p;
}

torch::Tensor cosine_cross_entropy(const torch::Tensor& cosine, const torch::Tensor& labels,
                                   double scale) {
  return torch::nn::functional::cross_entropy(scale * cosine, labels);
}

}  // namespace digfleet::perception::model
