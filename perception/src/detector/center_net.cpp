#include "detector/center_net.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "model/tagged_archive.hpp"

namespace digfleet::perception::detector {
namespace {

constexpr const char* kFormat = "digfleet-cnn-detector-1";
using model::first_line;

}  // namespace

ConvUnitImpl::ConvUnitImpl(int in, int out, int stride)
    : conv(register_module(
          "conv", model::InferenceConv2d(
                      torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)))),
      norm(register_module("norm", torch::nn::BatchNorm2d(out))) {}

torch::Tensor ConvUnitImpl::forward(const torch::Tensor& x) {
  return torch::relu(norm(conv(x)));
}

CenterNetImpl::CenterNetImpl(const CnnDetectorConfig& c) {
  int in = 3;
  for (std::size_t s = 0; s < c.stage_channels.size(); ++s) {
    const int out = c.stage_channels[s];
    torch::nn::Sequential stage;
    stage->push_back(ConvUnit(in, out, 2));
    if (s > 0) stage->push_back(ConvUnit(out, out, 1));  // the 1/2 stage stays one unit: cheap
    stages.push_back(register_module("stage" + std::to_string(s), stage));
    if (s > 0) {
      laterals.push_back(register_module(
          "lateral" + std::to_string(s),
          model::InferenceConv2d(torch::nn::Conv2dOptions(out, c.pyramid_channels, 1))));
    }
    in = out;
  }
  smooth = register_module("smooth", ConvUnit(c.pyramid_channels, c.head_channels, 1));
  head = register_module("head", model::InferenceConv2d(torch::nn::Conv2dOptions(
                                     c.head_channels, kOutputChannels, 1)));
  // The heat map starts at a prior of 0.01 everywhere, as in CenterNet, so that the focal loss of
  // the many background cells does not swamp the first steps.
  torch::NoGradGuard no_grad;
  head->bias.zero_();
  head->bias[0].fill_(-std::log((1 - 0.01) / 0.01));
}

torch::Tensor CenterNetImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> features;
  torch::Tensor f = x;
  for (auto& stage : stages) {
    f = stage->forward(f);
    features.push_back(f);
  }
  // Top-down: from the deepest stage to 1/4, upsampling by two and adding each lateral.
  torch::Tensor top = laterals.back()(features.back());
  for (int s = static_cast<int>(laterals.size()) - 2; s >= 0; --s) {
    const auto& lateral = features[static_cast<std::size_t>(s) + 1];
    top = laterals[static_cast<std::size_t>(s)](lateral) +
          torch::nn::functional::interpolate(
              top, torch::nn::functional::InterpolateFuncOptions()
                       .size(std::vector<int64_t>{lateral.size(2), lateral.size(3)})
                       .mode(torch::kNearest));
  }
  return head(smooth(torch::relu(top)));
}

std::string config_to_json(const CnnDetectorConfig& c) {
  return nlohmann::json{{"stage_channels", c.stage_channels},
                        {"pyramid_channels", c.pyramid_channels},
                        {"head_channels", c.head_channels}}
      .dump();
}

Result<CnnDetectorConfig> config_from_json(const std::string& text, const std::string& source) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error{source + ": the configuration is not JSON"};
  CnnDetectorConfig c;
  try {
    c.stage_channels = j.value("stage_channels", c.stage_channels);
    c.pyramid_channels = j.value("pyramid_channels", c.pyramid_channels);
    c.head_channels = j.value("head_channels", c.head_channels);
  } catch (const nlohmann::json::exception& e) {
    return Error{source + ": configuration: " + e.what()};
  }
  if (c.stage_channels.size() != 5) {
    return Error{source + ": stage_channels must list 5 stages (1/2 .. 1/32)"};
  }
  for (int channels : c.stage_channels) {
    if (channels < 1 || channels > 1024) return Error{source + ": stage_channels out of 1..1024"};
  }
  if (c.pyramid_channels < 1 || c.head_channels < 1) {
    return Error{source + ": pyramid_channels and head_channels must be positive"};
  }
  return c;
}

torch::Tensor frame_to_input(const cv::Mat& bgr) {
  const int rows = (bgr.rows + kInputMultiple - 1) / kInputMultiple * kInputMultiple;
  const int cols = (bgr.cols + kInputMultiple - 1) / kInputMultiple * kInputMultiple;
  cv::Mat padded;
  cv::copyMakeBorder(bgr, padded, 0, rows - bgr.rows, 0, cols - bgr.cols, cv::BORDER_REPLICATE);
  cv::Mat scaled;
  padded.convertTo(scaled, CV_32FC3, 1.0 / 255.0, -0.5);
  return torch::from_blob(scaled.data, {1, rows, cols, 3}, torch::kFloat32)
      .permute({0, 3, 1, 2})
      .contiguous();
}

Targets encode_targets(const std::vector<cv::Rect2d>& boxes, int rows, int cols,
                       double regression_min_heat) {
  Targets t{torch::zeros({1, rows, cols}), torch::zeros({4, rows, cols}),
            torch::zeros({1, rows, cols}), torch::zeros({1, rows, cols})};
  auto heat = t.heat.accessor<float, 3>();
  auto regression = t.regression.accessor<float, 3>();
  auto mask = t.mask.accessor<float, 3>();
  auto weight = t.regression_weight.accessor<float, 3>();
  constexpr double kStride = kOutputStride;
  for (const auto& box : boxes) {
    if (box.width <= 0 || box.height <= 0) continue;
    const double cx = (box.x + box.width / 2) / kStride, cy = (box.y + box.height / 2) / kStride;
    const int ix = std::clamp(static_cast<int>(std::floor(cx)), 0, cols - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(cy)), 0, rows - 1);
    const auto regress_at = [&](int y, int x, float w) {
      weight[0][y][x] = w;
      regression[0][y][x] = static_cast<float>(cx - x);
      regression[1][y][x] = static_cast<float>(cy - y);
      regression[2][y][x] = static_cast<float>(std::log(box.width / kStride));
      regression[3][y][x] = static_cast<float>(std::log(box.height / kStride));
    };
    // The spread grows with the box (a sixth of its side in cells), never under 0.6 cells.
    const double sx = std::max(0.6, box.width / kStride / 6),
                 sy = std::max(0.6, box.height / kStride / 6);
    const int rx = static_cast<int>(std::ceil(3 * sx)), ry = static_cast<int>(std::ceil(3 * sy));
    for (int y = std::max(0, iy - ry); y <= std::min(rows - 1, iy + ry); ++y) {
      for (int x = std::max(0, ix - rx); x <= std::min(cols - 1, ix + rx); ++x) {
        const double dx = x - ix, dy = y - iy;
        const float g =
            static_cast<float>(std::exp(-(dx * dx) / (2 * sx * sx) - (dy * dy) / (2 * sy * sy)));
        if (g >= regression_min_heat && g > weight[0][y][x] && mask[0][y][x] == 0) {
          regress_at(y, x, g);
        }
        heat[0][y][x] = std::max(heat[0][y][x], g);
      }
    }
    heat[0][iy][ix] = 1.0f;
    mask[0][iy][ix] = 1.0f;
    regress_at(iy, ix, 1.0f);
  }
  return t;
}

torch::Tensor center_loss(const torch::Tensor& output, const torch::Tensor& heat,
                          const torch::Tensor& regression, const torch::Tensor& mask,
                          const torch::Tensor& regression_weight) {
  const auto logits = output.narrow(1, 0, 1);
  const auto p = torch::sigmoid(logits).clamp(1e-4, 1 - 1e-4);
  const auto people = mask.sum().clamp_min(1.0);
  const auto positive = torch::log(p) * (1 - p).pow(2) * mask;
  const auto negative = torch::log(1 - p) * p.pow(2) * (1 - heat).pow(4) * (1 - mask);
  const auto focal = -(positive.sum() + negative.sum()) / people;
  const auto l1 = (output.narrow(1, 1, 4) - regression).abs() * regression_weight;
  return focal + l1.sum() / regression_weight.sum().clamp_min(1.0);
}

std::vector<Detection> decode(const torch::Tensor& output, int width, int height,
                              const CnnDetectorOptions& options) {
  const auto heat = torch::sigmoid(output[0]).unsqueeze(0).unsqueeze(0);
  const auto pooled = torch::max_pool2d(heat, 3, 1, 1);
  const auto peaks = (heat == pooled).logical_and(heat >= options.min_score).squeeze();
  const auto where = peaks.nonzero();  // (n, 2): row, column
  const auto h = heat.squeeze();
  const auto out = output.contiguous();
  auto o = out.accessor<float, 3>();
  auto hm = h.accessor<float, 2>();
  std::vector<Detection> found;
  for (int64_t k = 0; k < where.size(0); ++k) {
    const int y = static_cast<int>(where[k][0].item<int64_t>());
    const int x = static_cast<int>(where[k][1].item<int64_t>());
    const double cx = (x + o[1][y][x]) * kOutputStride, cy = (y + o[2][y][x]) * kOutputStride;
    const double w = std::exp(std::clamp(o[3][y][x], -4.0f, 8.0f)) * kOutputStride;
    const double bh = std::exp(std::clamp(o[4][y][x], -4.0f, 8.0f)) * kOutputStride;
    const cv::Rect2d box =
        cv::Rect2d(cx - w / 2, cy - bh / 2, w, bh) & cv::Rect2d(0, 0, width, height);
    if (box.width < 2 || box.height < 2) continue;
    found.push_back({box, static_cast<double>(hm[y][x])});
  }
  found = non_maximum_suppression(std::move(found), options.nms_iou);
  if (static_cast<int>(found.size()) > options.max_detections) {
    found.resize(static_cast<std::size_t>(options.max_detections));
  }
  return found;
}

torch::Tensor unmirror_output(const torch::Tensor& mirrored) {
  auto output = mirrored.flip({-1});
  auto offset_x = output.select(-3, 1);
  return torch::cat({output.narrow(-3, 0, 1), (1 - offset_x).unsqueeze(-3),
                     output.narrow(-3, 2, kOutputChannels - 2)},
                    -3);
}

Status save_model(CenterNet& net, const CnnDetectorConfig& config,
                  const std::filesystem::path& file) {
  try {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    return model::save_tagged_archive(archive, kFormat, config_to_json(config), file);
  } catch (const std::exception& e) {
    return Error{file.string() + ": cannot write the model: " + first_line(e.what())};
  }
}

Result<LoadedModel> load_model(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return Error{file.string() + ": detector model file not found"};
  }
  try {
    torch::serialize::InputArchive archive;
    auto config_text = model::load_tagged_archive(archive, file, kFormat, "CNN detector model");
    if (!config_text) return config_text.error();
    auto config = config_from_json(*config_text, file.string());
    if (!config) return config.error();
    LoadedModel loaded{*config, CenterNet(*config)};
    loaded.net->load(archive);
    loaded.net->eval();
    return loaded;
  } catch (const std::exception& e) {
    return Error{file.string() + ": cannot read the detector model (wrong or truncated file): " +
                 first_line(e.what())};
  }
}

}  // namespace digfleet::perception::detector
