#pragma once
// --flow-preset, shared by preprocess, eval and recognize: which DIS preset computes the clip
// tensors' flow channels.

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/perception/clip_tensor.hpp"

namespace digfleet::app {

namespace detail {
inline CLI::Option* add_flow_preset(CLI::App* cmd, std::function<void(perception::FlowPreset)> set,
                                    const std::string& help) {
  std::vector<std::string> names;
  for (const perception::FlowPreset preset : perception::kFlowPresets)
    names.emplace_back(perception::flow_preset_name(preset));
  return cmd
      ->add_option_function<std::string>(
          "--flow-preset",
          [set = std::move(set)](const std::string& name) {
            set(*perception::parse_flow_preset(name));
          },
          help)
      ->check(CLI::IsMember(names));
}
}  // namespace detail

// preprocess: the preset the cache's flow is computed with (medium unless given).
inline void add_flow_preset_option(CLI::App* cmd, perception::FlowPreset& preset) {
  detail::add_flow_preset(
      cmd, [&preset](perception::FlowPreset given) { preset = given; },
      "DIS preset of the flow channels: medium, fast or ultrafast (cheaper); a model trained on "
      "the cache records it (model.flow_preset)")
      ->default_str(perception::flow_preset_name(preset));
}

// eval and recognize: a preset other than the one the model learnt (model.flow_preset).
inline void add_flow_preset_option(CLI::App* cmd, std::optional<perception::FlowPreset>& preset) {
  detail::add_flow_preset(
      cmd, [&preset](perception::FlowPreset given) { preset = given; },
      "DIS preset of the flow channels: ultrafast, fast or medium (default: the one the model "
      "learnt, model.flow_preset; medium for the shipped model)");
}

}  // namespace digfleet::app
