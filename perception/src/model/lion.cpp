#include "model/lion.hpp"

#include <string>

namespace digfleet::perception::model {

namespace {
std::string key_of(const torch::Tensor& p) {
  return c10::guts::to_string(p.unsafeGetTensorImpl());
}
}  // namespace

Lion::Lion(std::vector<torch::optim::OptimizerParamGroup> groups, LionOptions defaults)
    : torch::optim::Optimizer(std::move(groups), std::make_unique<LionOptions>(defaults)) {
  TORCH_CHECK(defaults.lr() >= 0, "Lion: invalid learning rate ", defaults.lr());
  TORCH_CHECK(defaults.beta1() >= 0 && defaults.beta1() < 1, "Lion: invalid beta1");
  TORCH_CHECK(defaults.beta2() >= 0 && defaults.beta2() < 1, "Lion: invalid beta2");
  TORCH_CHECK(defaults.weight_decay() >= 0, "Lion: invalid weight decay");
}

Lion::Lion(std::vector<torch::Tensor> params, LionOptions defaults)
    : Lion({torch::optim::OptimizerParamGroup(std::move(params))}, defaults) {}

torch::Tensor Lion::step(LossClosure closure) {
  torch::NoGradGuard no_grad;
  torch::Tensor loss;
  if (closure) {
    at::AutoGradMode enable_grad(true);
    loss = closure();
  }
  for (auto& group : param_groups_) {
    const auto& options = static_cast<const LionOptions&>(group.options());
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      const auto& grad = p.grad();
      auto& slot = state_[key_of(p)];
      if (!slot) {
        auto state = std::make_unique<LionParamState>();
        state->exp_avg(torch::zeros_like(p));
        slot = std::move(state);
      }
      auto& exp_avg = static_cast<LionParamState&>(*slot).exp_avg();
      if (options.weight_decay() != 0) p.mul_(1 - options.lr() * options.weight_decay());
      const auto update = exp_avg * options.beta1() + grad * (1 - options.beta1());
      p.add_(torch::sign(update), -options.lr());
      exp_avg.mul_(options.beta2()).add_(grad, 1 - options.beta2());
    }
  }
  return loss;
}

void Lion::save(torch::serialize::OutputArchive& archive) const {
  int index = 0;
  for (const auto& group : param_groups_) {
    for (const auto& p : group.params()) {
      const auto found = state_.find(key_of(p));
      if (found != state_.end()) {
        archive.write("exp_avg/" + std::to_string(index),
                      static_cast<const LionParamState&>(*found->second).exp_avg(), true);
      }
      ++index;
    }
  }
}

void Lion::load(torch::serialize::InputArchive& archive) {
  int index = 0;
  for (const auto& group : param_groups_) {
    for (const auto& p : group.params()) {
      torch::Tensor buffer;
      if (archive.try_read("exp_avg/" + std::to_string(index), buffer, true)) {
        auto state = std::make_unique<LionParamState>();
        state->exp_avg(buffer);
        state_[key_of(p)] = std::move(state);
      }
      ++index;
    }
  }
}

}  // namespace digfleet::perception::model
