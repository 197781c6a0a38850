#pragma once
// An exponential moving average of a network's weights (Polyak averaging, as timm's ModelEmaV2
// keeps one): after each optimizer step every floating-point parameter and buffer (batch norm's
// running statistics too) moves towards the network's by 1 - decay; integer buffers (batch norm's
// step count) are copied. Validation and the saved model use the average while training goes on
// with the network's own weights.

#include <torch/torch.h>

#include <vector>

namespace digfleet::perception::model {

// The decay at an update (0-based `step`): min(decay, (1 + step) / (10 + step)), so the first
// updates follow the network closely and the average forgets its start (timm's warm-up). Pure.
double average_decay_at(double decay, int64_t step);

// `average` moved towards `current`, tensor by tensor: a <- decay a + (1 - decay) c for floating
// tensors, a <- c for the others. The two lists must match in length and shapes.
void update_average(std::vector<torch::Tensor>& average, const std::vector<torch::Tensor>& current,
                    double decay);

// A module's parameters and then its buffers, in registration order: the tensors an average
// keeps (sharing storage with the module, so copying into them changes it).
std::vector<torch::Tensor> averaged_tensors(const torch::nn::Module& module);

// Deep copies of the tensors (the average's own storage).
std::vector<torch::Tensor> cloned(const std::vector<torch::Tensor>& tensors);

// Copies `from` into `to`, tensor by tensor, without recording gradients.
void copy_into(std::vector<torch::Tensor>& to, const std::vector<torch::Tensor>& from);

}  // namespace digfleet::perception::model
