#pragma once
// Convolutions that run on oneDNN when no gradient is wanted (private: includes torch).
//
// libtorch 1.13 sends a convolution of one small input (batch 1, under about 20,000 values, or a
// 1x1 kernel on one thread) to its native im2col kernel, which is 2 to 7 times slower on this
// CPU than oneDNN, the kernel it picks for training batches. A recognizer classifies one window
// at a time and a detector searches one frame, so their convolutions are called here through
// oneDNN directly: the same weights, the same result within float rounding (about 1e-6).

#include <torch/torch.h>

namespace digfleet::perception::model {

// The convolution of `x` by the module's weights: oneDNN while gradients are off, libtorch has
// it and the module pads with zeros; else the module's own forward.
template <std::size_t D, typename Module>
torch::Tensor inference_convolution(Module& conv, const torch::Tensor& x) {
  const auto& o = conv.options;
  const auto* padding = c10::get_if<torch::ExpandingArray<D>>(&o.padding());
  const bool zeros = c10::holds_alternative<torch::enumtype::kZeros>(o.padding_mode());
  if (torch::GradMode::is_enabled() || !at::hasMKLDNN() || padding == nullptr || !zeros ||
      o.transposed() || x.dim() != static_cast<int64_t>(D) + 2 ||
      x.scalar_type() != torch::kFloat) {
    return conv.forward(x);
  }
  const c10::optional<torch::Tensor> bias =
      conv.bias.defined() ? c10::optional<torch::Tensor>(conv.bias) : c10::nullopt;
  return at::mkldnn_convolution(x.contiguous(), conv.weight, bias, **padding, *o.stride(),
                                *o.dilation(), o.groups());
}

// Conv2d and Conv3d whose forward is inference_convolution; same parameters and file layout.
struct InferenceConv2dImpl : torch::nn::Conv2dImpl {
  using torch::nn::Conv2dImpl::Conv2dImpl;
  torch::Tensor forward(const torch::Tensor& x) {
    return inference_convolution<2>(static_cast<torch::nn::Conv2dImpl&>(*this), x);
  }
};
TORCH_MODULE(InferenceConv2d);

struct InferenceConv3dImpl : torch::nn::Conv3dImpl {
  using torch::nn::Conv3dImpl::Conv3dImpl;
  torch::Tensor forward(const torch::Tensor& x) {
    return inference_convolution<3>(static_cast<torch::nn::Conv3dImpl&>(*this), x);
  }
};
TORCH_MODULE(InferenceConv3d);

}  // namespace digfleet::perception::model
