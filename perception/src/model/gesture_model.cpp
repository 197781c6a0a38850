#include "digfleet/perception/gesture_model.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "model/augment.hpp"
#include "model/model_impl.hpp"
#include "model/tagged_archive.hpp"

namespace digfleet::perception {
namespace {

constexpr const char* kFormat = "digfleet-dignet-1";
using model::first_line;

// "a, b, c" from a list of names.
template <std::size_t N>
std::string joined(const std::array<const char*, N>& names) {
  std::string out;
  for (const char* name : names) out += std::string(out.empty() ? "" : ", ") + name;
  return out;
}

template <std::size_t N>
bool is_one_of(const std::array<const char*, N>& names, const std::string& value) {
  return std::find(names.begin(), names.end(), value) != names.end();
}

}  // namespace

namespace model {

DigNetOptions to_options(const ModelConfig& c) {
  DigNetOptions o;
  o.classes = kClassCount;
  o.frames = c.frames;
  o.size = c.size;
  o.input_pool = c.input_pool;
  o.stem_downsample = c.stem_downsample;
  o.stem_channels = c.stem_channels;
  o.deep_stem = c.stem == "deep" || c.stem == "strided";
  o.strided_stem = c.stem == "strided";
  o.graph_channels = c.graph_channels;
  o.dada_blocks = c.dada_blocks;
  o.ray_half_taps = c.ray_half_taps;
  o.dada_ray_step = c.dada_ray_step;
  o.stg_blocks = c.stg_blocks;
  o.transformer_layers = c.transformer_layers;
  o.heads = c.heads;
  o.laplacian_dims = c.laplacian_dims;
  o.embedding = c.embedding;
  o.dropout = c.dropout;
  o.use_dada = c.use_dada;
  o.use_stg = c.use_stg;
  o.use_transformer = c.use_transformer;
  o.use_flow = c.use_flow;
  o.motion_rgb = c.motion_rgb;
  o.flow_gain = c.flow_gain;
  o.pose_stream = c.pose_stream;
  return o;
}

Result<torch::Tensor> stack_clips(const std::vector<ClipTensor>& clips, const ModelConfig& config) {
  const int64_t per_clip =
      int64_t{config.frames} * ClipTensor::kChannels * config.size * config.size;
  auto batch = torch::empty({static_cast<int64_t>(clips.size()), config.frames,
                             ClipTensor::kChannels, config.size, config.size});
  float* out = batch.data_ptr<float>();
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const ClipTensor& c = clips[i];
    if (c.frames != config.frames || c.size != config.size ||
        static_cast<int64_t>(c.data.size()) != per_clip) {
      return Error{"clip " + std::to_string(i) + " is " + std::to_string(c.frames) + " frames of " +
                   std::to_string(c.size) + " px; the model takes " +
                   std::to_string(config.frames) + " frames of " + std::to_string(config.size) +
                   " px"};
    }
    std::copy(c.data.begin(), c.data.end(), out + static_cast<int64_t>(i) * per_clip);
  }
  return batch;
}

}  // namespace model

std::string model_config_to_json(const ModelConfig& c) {
  nlohmann::json j = {{"architecture", c.architecture},
                      {"frames", c.frames},
                      {"size", c.size},
                      {"input_pool", c.input_pool},
                      {"stem_downsample", c.stem_downsample},
                      {"stem_channels", c.stem_channels},
                      {"stem", c.stem},
                      {"graph_channels", c.graph_channels},
                      {"dada_blocks", c.dada_blocks},
                      {"ray_half_taps", c.ray_half_taps},
                      {"stg_blocks", c.stg_blocks},
                      {"transformer_layers", c.transformer_layers},
                      {"heads", c.heads},
                      {"laplacian_dims", c.laplacian_dims},
                      {"embedding", c.embedding},
                      {"dropout", c.dropout},
                      {"cosine_scale", c.cosine_scale},
                      {"use_dada", c.use_dada},
                      {"use_stg", c.use_stg},
                      {"use_transformer", c.use_transformer},
                      {"use_flow", c.use_flow},
                      {"motion_rgb", c.motion_rgb},
                      {"flow_gain", c.flow_gain}};
  // Only models trained on another frame selection carry the key, so the files of the models
  // before it keep their bytes.
  if (c.selection_time_weight != ModelConfig{}.selection_time_weight)
    j["selection_time_weight"] = c.selection_time_weight;
  if (c.flow_preset != FlowPreset::kMedium) j["flow_preset"] = flow_preset_name(c.flow_preset);
  if (c.dada_ray_step != ModelConfig{}.dada_ray_step) j["dada_ray_step"] = c.dada_ray_step;
  if (c.compensate_camera_motion) j["compensate_camera_motion"] = true;
  if (c.pose_stream) j["pose_stream"] = true;
  if (c.architecture == "pose-route") j["pose_network_width"] = c.pose_network_width;
  return j.dump();
}

Result<ModelConfig> model_config_from_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Error{source + ": " + e.what()};
  }
  if (!j.is_object()) return Error{source + ": the model configuration must be a JSON object"};
  ModelConfig c;
  try {
    for (const auto& [key, value] : j.items()) {
      if (key == "architecture")
        c.architecture = value.get<std::string>();
      else if (key == "frames")
        c.frames = value.get<int>();
      else if (key == "size")
        c.size = value.get<int>();
      else if (key == "input_pool")
        c.input_pool = value.get<int>();
      else if (key == "stem_downsample")
        c.stem_downsample = value.get<int>();
      else if (key == "stem_channels")
        c.stem_channels = value.get<int>();
      else if (key == "stem")
        c.stem = value.get<std::string>();
      else if (key == "graph_channels")
        c.graph_channels = value.get<int>();
      else if (key == "dada_blocks")
        c.dada_blocks = value.get<int>();
      else if (key == "ray_half_taps")
        c.ray_half_taps = value.get<int>();
      else if (key == "dada_ray_step")
        c.dada_ray_step = value.get<double>();
      else if (key == "stg_blocks")
        c.stg_blocks = value.get<int>();
      else if (key == "transformer_layers")
        c.transformer_layers = value.get<int>();
      else if (key == "heads")
        c.heads = value.get<int>();
      else if (key == "laplacian_dims")
        c.laplacian_dims = value.get<int>();
      else if (key == "embedding")
        c.embedding = value.get<int>();
      else if (key == "dropout")
        c.dropout = value.get<double>();
      else if (key == "cosine_scale")
        c.cosine_scale = value.get<double>();
      else if (key == "use_dada")
        c.use_dada = value.get<bool>();
      else if (key == "use_stg")
        c.use_stg = value.get<bool>();
      else if (key == "use_transformer")
        c.use_transformer = value.get<bool>();
      else if (key == "use_flow")
        c.use_flow = value.get<bool>();
      else if (key == "motion_rgb")
        c.motion_rgb = value.get<bool>();
      else if (key == "flow_gain")
        c.flow_gain = value.get<double>();
      else if (key == "selection_time_weight")
        c.selection_time_weight = value.get<double>();
      else if (key == "flow_preset") {
        const auto preset = parse_flow_preset(value.get<std::string>());
        if (!preset) {
          return Error{source + ": model.flow_preset '" + value.get<std::string>() +
                       "' is not one of " + flow_preset_names()};
        }
        c.flow_preset = *preset;
      } else if (key == "compensate_camera_motion")
        c.compensate_camera_motion = value.get<bool>();
      else if (key == "pose_stream")
        c.pose_stream = value.get<bool>();
      else if (key == "pose_network_width")
        c.pose_network_width = value.get<int>();
      else
        return Error{source + ": model: unknown key '" + key + "'"};
    }
  } catch (const nlohmann::json::exception& e) {
    return Error{source + ": model: " + e.what()};
  }
  if (!is_one_of(kArchitectures, c.architecture)) {
    return Error{source + ": model.architecture '" + c.architecture + "' is not one of " +
                 joined(kArchitectures)};
  }
  if (c.pose_stream && c.architecture != "dignet") {
    return Error{source + ": model.pose_stream needs model.architecture \"dignet\", is \"" +
                 c.architecture + "\""};
  }
  if (c.pose_network_width < 4 || c.pose_network_width > 256 || c.pose_network_width % 2 != 0) {
    return Error{source + ": model.pose_network_width must be an even number in 4..256, is " +
                 std::to_string(c.pose_network_width)};
  }
  if (c.frames < 1 || c.frames > 128) return Error{source + ": model.frames must be in 1..128"};
  if (c.size < 16 || c.size > 512 || c.size % 8 != 0) {
    return Error{source + ": model.size must be a multiple of 8 in 16..512"};
  }
  if (!is_one_of(kStems, c.stem)) {
    return Error{source + ": model.stem '" + c.stem + "' is not one of " + joined(kStems)};
  }
  if (c.graph_channels % c.heads != 0) {
    return Error{source + ": model.graph_channels must be a multiple of model.heads"};
  }
  if (c.input_pool != 1 && c.input_pool != 2) {
    return Error{source + ": model.input_pool must be 1 or 2"};
  }
  if (c.stem_downsample != 4 && c.stem_downsample != 8) {
    return Error{source + ": model.stem_downsample must be 4 or 8"};
  }
  if (!(c.dada_ray_step > 0 && c.dada_ray_step <= 10)) {
    return Error{source + ": model.dada_ray_step must be in (0, 10]"};
  }
  if (!(c.flow_gain > 0 && c.flow_gain <= 100)) {
    return Error{source + ": model.flow_gain must be in (0, 100]"};
  }
  if (!(c.selection_time_weight >= 0 && c.selection_time_weight <= 100)) {
    return Error{source + ": model.selection_time_weight must be in [0, 100]"};
  }
  const int reach = 2 * c.stem_downsample;
  if ((c.size / c.input_pool) % reach != 0) {
    return Error{source + ": model.size / model.input_pool must be a multiple of " +
                 std::to_string(reach)};
  }
  const int side = c.size / c.input_pool / reach;
  const int nodes = ((c.frames + 1) / 2) * side * side;
  if (c.laplacian_dims < 1 || c.laplacian_dims >= nodes) {
    return Error{source + ": model.laplacian_dims must be in 1.." + std::to_string(nodes - 1)};
  }
  return c;
}

GestureModel::GestureModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GestureModel::GestureModel(GestureModel&&) noexcept = default;
GestureModel& GestureModel::operator=(GestureModel&&) noexcept = default;
GestureModel::~GestureModel() = default;

Result<GestureModel> GestureModel::create(const ModelConfig& config, std::uint64_t seed) {
  // Validate through the JSON path so that create() and load() accept the same configurations.
  auto checked = model_config_from_json(model_config_to_json(config), "model configuration");
  if (!checked) return checked.error();
  try {
    torch::manual_seed(seed);
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    impl->net = model::make_classifier(config);
    impl->net->eval();
    return GestureModel(std::move(impl));
  } catch (const std::exception& e) {
    return Error{"cannot build " + config.architecture + ": " + first_line(e.what())};
  }
}

Result<GestureModel> GestureModel::load(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return Error{file.string() + ": no such model file"};
  }
  try {
    torch::serialize::InputArchive archive;
    auto config_text = model::load_tagged_archive(archive, file, kFormat, "DiG-Net model");
    if (!config_text) return config_text.error();
    auto config = model_config_from_json(*config_text, file.string());
    if (!config) return config.error();
    auto impl = std::make_unique<Impl>();
    impl->config = *config;
    impl->net = model::make_classifier(*config);
    impl->net->load(archive);
    impl->net->eval();
    return GestureModel(std::move(impl));
  } catch (const std::exception& e) {
    return Error{file.string() +
                 ": cannot read the model (wrong or truncated file): " + first_line(e.what())};
  }
}

Status GestureModel::save(const std::filesystem::path& file) const {
  try {
    torch::serialize::OutputArchive archive;
    impl_->net->save(archive);
    return model::save_tagged_archive(archive, kFormat, model_config_to_json(impl_->config), file);
  } catch (const std::exception& e) {
    return Error{file.string() + ": cannot write the model: " + first_line(e.what())};
  }
}

Result<std::vector<Prediction>> GestureModel::predict(const std::vector<ClipTensor>& clips,
                                                      const InferenceOptions& options) const {
  if (clips.empty()) return std::vector<Prediction>{};
  auto batch = model::stack_clips(clips, impl_->config);
  if (!batch) return batch.error();
  torch::NoGradGuard no_grad;
  const bool was_training = impl_->net->is_training();
  impl_->net->eval();
  const auto classify = [&](const torch::Tensor& x) {
    return torch::softmax(impl_->net->forward(x).cosine * impl_->config.cosine_scale, 1);
  };
  auto probabilities = classify(*batch);
  if (options.mirror) {
    const auto mirrored = model::mirrored_scores(classify(model::mirrored_clips(*batch)));
    probabilities = (probabilities + mirrored) / 2;
  }
  probabilities = probabilities.to(torch::kDouble).contiguous();
  if (was_training) impl_->net->train();
  std::vector<Prediction> out(clips.size());
  const double* p = probabilities.data_ptr<double>();
  for (std::size_t i = 0; i < clips.size(); ++i) {
    Prediction& pred = out[i];
    for (int c = 0; c < kClassCount; ++c) pred.probabilities[c] = p[i * kClassCount + c];
    for (int c = 0; c < kClassCount; ++c) {
      if (pred.label < 0 || pred.probabilities[c] > pred.confidence) {
        pred.label = c;
        pred.confidence = pred.probabilities[c];
      }
    }
  }
  return out;
}

Result<Prediction> GestureModel::predict(const ClipTensor& clip,
                                         const InferenceOptions& options) const {
  auto all = predict(std::vector<ClipTensor>{clip}, options);
  if (!all) return all.error();
  return all->front();
}

const ModelConfig& GestureModel::config() const {
  return impl_->config;
}

std::int64_t GestureModel::parameter_count() const {
  std::int64_t count = 0;
  for (const auto& p : impl_->net->parameters()) count += p.numel();
  return count;
}

void set_inference_threads(int threads) {
  torch::set_num_threads(std::max(1, threads));
}

}  // namespace digfleet::perception
