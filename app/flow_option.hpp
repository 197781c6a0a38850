#pragma once
// --flow-preset, shared by preprocess, eval and recognize: which DIS preset computes the clip
// tensors' flow channels.

#include <CLI/CLI.hpp>

#include "digfleet/perception/clip_tensor.hpp"

namespace digfleet::app {

inline void add_flow_preset_option(CLI::App* cmd, perception::FlowPreset& preset) {
  cmd->add_option_function<std::string>(
         "--flow-preset",
         [&preset](const std::string& name) { preset = *perception::parse_flow_preset(name); },
         "DIS preset of the flow channels: medium (what the shipped model learnt), fast or "
         "ultrafast (cheaper)")
      ->check(CLI::IsMember({"ultrafast", "fast", "medium"}))
      ->default_str(perception::flow_preset_name(preset));
}

}  // namespace digfleet::app
