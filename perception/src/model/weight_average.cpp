#include "model/weight_average.hpp"

#include <algorithm>

namespace digfleet::perception::model {

double average_decay_at(double decay, int64_t step) {
  return std::min(decay, double(1 + step) / double(10 + step));
}

void update_average(std::vector<torch::Tensor>& average, const std::vector<torch::Tensor>& current,
                    double decay) {
  TORCH_CHECK(average.size() == current.size(), "weight average: ", average.size(),
              " tensors against the network's ", current.size());
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < average.size(); ++i) {
    if (average[i].is_floating_point()) {
      average[i].mul_(decay).add_(current[i].detach(), 1.0 - decay);
    } else {
      average[i].copy_(current[i]);
    }
  }
}

std::vector<torch::Tensor> averaged_tensors(const torch::nn::Module& module) {
  std::vector<torch::Tensor> tensors = module.parameters();
  for (const torch::Tensor& b : module.buffers()) tensors.push_back(b);
  return tensors;
}

std::vector<torch::Tensor> cloned(const std::vector<torch::Tensor>& tensors) {
  std::vector<torch::Tensor> copies;
  copies.reserve(tensors.size());
  for (const torch::Tensor& t : tensors) copies.push_back(t.detach().clone());
  return copies;
}

void copy_into(std::vector<torch::Tensor>& to, const std::vector<torch::Tensor>& from) {
  TORCH_CHECK(to.size() == from.size(), "weight average: ", to.size(), " tensors against ",
              from.size());
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < to.size(); ++i) to[i].copy_(from[i]);
}

}  // namespace digfleet::perception::model
