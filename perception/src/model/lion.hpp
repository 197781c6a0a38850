#pragma once
// Lion (Chen et al. 2023, "Symbolic Discovery of Optimization Algorithms") as a
// torch::optim::Optimizer:
//   c = beta1 m + (1 - beta1) g;  p -= lr (sign(c) + wd p);  m = beta2 m + (1 - beta2) g.

#include <torch/torch.h>

namespace digfleet::perception::model {

struct LionOptions : public torch::optim::OptimizerCloneableOptions<LionOptions> {
  explicit LionOptions(double lr = 1e-4) : lr_(lr) {}
  TORCH_ARG(double, lr);
  TORCH_ARG(double, beta1) = 0.9;
  TORCH_ARG(double, beta2) = 0.99;
  TORCH_ARG(double, weight_decay) = 0.0;  // decoupled, scaled by lr as in the paper
  double get_lr() const override { return lr(); }
  void set_lr(const double lr) override { this->lr(lr); }
};

struct LionParamState : public torch::optim::OptimizerCloneableParamState<LionParamState> {
  TORCH_ARG(torch::Tensor, exp_avg);
};

class Lion : public torch::optim::Optimizer {
 public:
  Lion(std::vector<torch::optim::OptimizerParamGroup> groups, LionOptions defaults);
  Lion(std::vector<torch::Tensor> params, LionOptions defaults);
  torch::Tensor step(LossClosure closure = nullptr) override;
  // Momentum buffers in parameter order (for checkpoints).
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;
};

}  // namespace digfleet::perception::model
