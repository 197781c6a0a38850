#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "digfleet/experiments/experiments.hpp"

namespace digfleet::experiments {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::vector<std::string> kAblations = {
    "without-dada", "without-stg",  "without-transformer", "cross-entropy",
    "short-window", "without-flow", "without-augmentation"};

template <typename T>
Status read_value(const json& value, T& target, const std::string& where) {
  try {
    target = value.get<T>();
  } catch (const json::exception& e) {
    return Error{where + ": " + e.what()};
  }
  return Status::success();
}

Status check_counts(const std::vector<int>& values, int least, const std::string& where) {
  for (const int v : values) {
    if (v < least) return Error{where + ": every value must be at least " + std::to_string(least)};
  }
  return Status::success();
}

}  // namespace

Result<ExperimentsConfig> load_experiments_config(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Error{file.string() + ": cannot open the experiments configuration"};
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    return Error{file.string() + ": " + e.what()};
  }
  if (!j.is_object()) return Error{file.string() + ": must be a JSON object"};
  ExperimentsConfig c;
  const std::string w = file.string();
  for (const auto& [key, value] : j.items()) {
    const std::string where = w + ": " + key;
    Status s = Status::success();
    if (key == "training") {
      auto training = perception::parse_train_config(value.dump(), w + ": training");
      if (!training) return training.error();
      c.training = *training;
    } else if (key == "train_data" || key == "val_data" || key == "test_data" ||
               key == "test_detector") {
      std::string path;
      s = read_value(value, path, where);
      (key == "train_data"  ? c.train_data
       : key == "val_data"  ? c.val_data
       : key == "test_data" ? c.test_data
                            : c.test_detector) = path;
    } else if (key == "train_clips") {
      s = read_value(value, c.train_clips, where);
    } else if (key == "val_clips") {
      s = read_value(value, c.val_clips, where);
    } else if (key == "test_clips") {
      s = read_value(value, c.test_clips, where);
    } else if (key == "architectures") {
      s = read_value(value, c.architectures, where);
      for (const std::string& a : c.architectures) {
        if (std::find(perception::kArchitectures.begin(), perception::kArchitectures.end(), a) ==
            perception::kArchitectures.end()) {
          return Error{where + ": unknown architecture '" + a + "'"};
        }
      }
    } else if (key == "ablations") {
      s = read_value(value, c.ablations, where);
      for (const std::string& a : c.ablations) {
        if (std::find(kAblations.begin(), kAblations.end(), a) == kAblations.end()) {
          return Error{where + ": unknown ablation '" + a +
                       "' (without-dada, without-stg, without-transformer, cross-entropy, "
                       "short-window, without-flow, without-augmentation)"};
        }
      }
    } else if (key == "repeat_seeds") {
      s = read_value(value, c.repeat_seeds, where);
    } else if (key == "short_window_frames") {
      s = read_value(value, c.short_window_frames, where);
    } else if (key == "training_sizes") {
      s = read_value(value, c.training_sizes, where);
      if (s) s = check_counts(c.training_sizes, 1, where);
    } else if (key == "subsets") {
      s = read_value(value, c.subsets, where);
    } else if (key == "window_lengths") {
      s = read_value(value, c.window_lengths, where);
      if (s) s = check_counts(c.window_lengths, 1, where);
    } else if (key == "window_train_clips") {
      s = read_value(value, c.window_train_clips, where);
    } else if (key == "base_classes") {
      s = read_value(value, c.base_classes, where);
      if (s && (c.base_classes < 1 || c.base_classes >= perception::kClassCount)) {
        return Error{where + ": must be in 1..12"};
      }
    } else if (key == "shots") {
      s = read_value(value, c.shots, where);
      if (s) s = check_counts(c.shots, 1, where);
    } else if (key == "finetune_learning_rate_scale") {
      s = read_value(value, c.finetune_learning_rate_scale, where);
    } else if (key == "finetune_epochs") {
      s = read_value(value, c.finetune_epochs, where);
    } else if (key == "gss_window_frames") {
      s = read_value(value, c.gss_window_frames, where);
    } else if (key == "gss_stride_frames") {
      s = read_value(value, c.gss_stride_frames, where);
      if (s && c.gss_stride_frames < 1) return Error{where + ": must be at least 1"};
    } else if (key == "threads") {
      s = read_value(value, c.threads, where);
    } else {
      return Error{w + ": unknown key '" + key + "'"};
    }
    if (!s) return s.error();
  }
  if (c.subsets < 1) return Error{w + ": subsets: must be at least 1"};
  if (c.finetune_epochs < 1) return Error{w + ": finetune_epochs: must be at least 1"};
  return c;
}

}  // namespace digfleet::experiments
