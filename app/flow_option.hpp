#pragma once
// --flow-preset and --compensate-camera-motion, shared by preprocess, eval, eval-stream and
// recognize: which DIS preset computes the clip tensors' flow channels, and whether the camera's
// motion is taken out of their crops.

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

// preprocess: the cache's crops with the camera's motion taken out (a model trained on the cache
// records it).
inline void add_camera_motion_flag(CLI::App* cmd, bool& compensate) {
  cmd->add_flag("--compensate-camera-motion", compensate,
                "Take the camera's motion (shake) out of the crops and the flow: the boxes' "
                "steady line in the scene's coordinates, each flow partner cropped where the scene "
                "moved; a model trained on the cache records it (model.compensate_camera_motion)");
}

// eval, eval-stream and recognize: on by default, whatever the model learnt
// (perception::RecognizerConfig::compensate_camera_motion).
inline void add_camera_motion_option(CLI::App* cmd, bool& compensate) {
  cmd->add_option("--compensate-camera-motion", compensate,
                  "on or off: take a shaking camera's motion out of the crops and the flow; a "
                  "window that does not shake is the same either way")
      ->default_str(compensate ? "on" : "off");
}

}  // namespace digfleet::app
