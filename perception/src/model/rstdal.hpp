#pragma once
// RSTDAL, the Radiometric Spatio-Temporal Depth Attenuation Loss (paper eqs. 5 and 6): an
// additive cosine margin that grows with the gesture's distance rho and its motion magnitude xi.

#include <torch/torch.h>

#include "digfleet/perception/training.hpp"

namespace digfleet::perception::model {

// Eq. 5, pure: M = g1 (1 - exp(-mu rho)) + g2 (1 - 1 / (1 + (rho / rho0)^2)) + g3 (1 - exp(-lambda
// xi)).
double rstdal_margin(double rho_m, double xi_px, const MarginParameters& p);

// Eq. 6 over a batch: cosine (B, m) = <e_i, theta_j>, labels (B), rho (B) metres, xi (B) pixels.
// mu, rho0 and lambda are learnable (kept positive through their logarithms) when asked.
class RstdalLossImpl : public torch::nn::Module {
 public:
  RstdalLossImpl(MarginParameters initial, double scale, bool learnable);
  // margin_weight in [0, 1] scales the margin (the warm-up); 0 gives the cosine softmax CE.
  torch::Tensor forward(const torch::Tensor& cosine, const torch::Tensor& labels,
                        const torch::Tensor& rho_m, const torch::Tensor& xi_px,
                        double margin_weight = 1.0);
  torch::Tensor margin(const torch::Tensor& rho_m, const torch::Tensor& xi_px) const;
  MarginParameters current() const;

 private:
  MarginParameters initial_;
  double scale_;
  torch::Tensor log_mu_;
  torch::Tensor log_rho0_;
  torch::Tensor log_lambda_;
};
TORCH_MODULE(RstdalLoss);

// The cosine softmax cross-entropy: -log softmax(s cos)_y, averaged over the batch.
torch::Tensor cosine_cross_entropy(const torch::Tensor& cosine, const torch::Tensor& labels,
                                   double scale);

}  // namespace digfleet::perception::model
