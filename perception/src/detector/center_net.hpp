#pragma once
// The CNN person detector's network, targets, loss and decoding (private: includes torch).

#include <torch/torch.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "model/inference_conv.hpp"

namespace digfleet::perception::detector {

inline constexpr int kOutputStride = 4;    // output cell side (input pixels)
inline constexpr int kInputMultiple = 32;  // inputs are padded to a multiple of the deepest stride
inline constexpr int kOutputChannels = 5;  // heat logit, offset x, offset y, log w, log h

struct ConvUnitImpl : torch::nn::Module {
  ConvUnitImpl(int in, int out, int stride);
  torch::Tensor forward(const torch::Tensor& x);
  model::InferenceConv2d conv{nullptr};
  torch::nn::BatchNorm2d norm{nullptr};
};
TORCH_MODULE(ConvUnit);

// Five strided stages (two 3x3 units each from 1/4 on), a top-down pathway that adds the deeper
// features into the 1/4 map, and 1x1 heads. Input (B, 3, H, W) in [-0.5, 0.5], H and W multiples
// of 32; output (B, 5, H/4, W/4).
struct CenterNetImpl : torch::nn::Module {
  explicit CenterNetImpl(const CnnDetectorConfig& config);
  torch::Tensor forward(const torch::Tensor& x);
  std::vector<torch::nn::Sequential> stages;
  std::vector<model::InferenceConv2d> laterals;  // for stages 1/4 .. 1/32
  ConvUnit smooth{nullptr};
  model::InferenceConv2d head{nullptr};
};
TORCH_MODULE(CenterNet);

Result<CnnDetectorConfig> config_from_json(const std::string& text, const std::string& source);
std::string config_to_json(const CnnDetectorConfig& config);

// A BGR frame as the network's input: (1, 3, H', W') with H', W' padded up to multiples of 32
// (border replicated).
torch::Tensor frame_to_input(const cv::Mat& bgr);

// Training targets for one image of the output grid (rows x cols cells) and its person boxes
// (input pixels): a Gaussian heat map peaked at each box centre, with a mask of the centre cells,
// and the box's offset (from the cell to the centre) and log size at every cell whose heat target
// is at least `regression_min_heat` (1: the centre cells only), weighted by that heat; a cell two
// people share belongs to the one whose heat is higher there. (pure)
struct Targets {
  torch::Tensor heat;        // (1, rows, cols)
  torch::Tensor regression;  // (4, rows, cols): offset x, offset y (cells), log w, log h (cells)
  torch::Tensor mask;        // (1, rows, cols): 1 at centre cells
  torch::Tensor regression_weight;  // (1, rows, cols): the heat at regressed cells, 0 elsewhere
};
Targets encode_targets(const std::vector<cv::Rect2d>& boxes, int rows, int cols,
                       double regression_min_heat = 1.0);

// The penalty-reduced focal loss on the heat map (alpha 2, beta 4) normalized by the number of
// people, plus the L1 loss of offset and log size averaged over the regressed cells with their
// weights (with the centre cells only: the L1 loss at the centres per person). (B, 5, h, w)
// against stacked targets.
torch::Tensor center_loss(const torch::Tensor& output, const torch::Tensor& heat,
                          const torch::Tensor& regression, const torch::Tensor& mask,
                          const torch::Tensor& regression_weight);

// Heat-map peaks above min_score (3x3 local maxima) as boxes in input pixels, clipped to the
// image of width x height, best first, after non-maximum suppression. `output` is (5, h, w).
std::vector<Detection> decode(const torch::Tensor& output, int width, int height,
                              const CnnDetectorOptions& options);

// The output for an input mirrored left to right, mapped back onto the input's cells: flipped
// across, and the x offset measured from the other side of its cell (1 - x). Heat and log sizes
// are unchanged by a mirror. (B, 5, h, w) or (5, h, w), h and w of the padded input. (pure)
torch::Tensor unmirror_output(const torch::Tensor& mirrored);

// Model files: a torch archive tagged with the format and the configuration.
Status save_model(CenterNet& net, const CnnDetectorConfig& config,
                  const std::filesystem::path& file);
struct LoadedModel {
  CnnDetectorConfig config;
  CenterNet net{nullptr};
};
Result<LoadedModel> load_model(const std::filesystem::path& file);

}  // namespace digfleet::perception::detector
