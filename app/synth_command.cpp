// digfleet synth: writes a synthetic hyper-range gesture dataset (see DESIGN.md).

#include <spdlog/spdlog.h>
#include <cstdio>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "digfleet/synth/dataset.hpp"
#include "progress.hpp"

namespace digfleet::app {
namespace {

struct SynthArguments {
  synth::DatasetOptions options;
  std::string split = "train";
  std::string environment, lighting, clutter, degradation, sensor, gesture;
  std::string preview;
  std::string mocap = DIGFLEET_DEFAULT_MOCAP_DIR;
  bool no_mocap = false;
  bool quiet = false;
  bool poses_only = false;
};

template <typename T, typename Parse>
bool parse_choice(const std::string& flag, const std::string& text, Parse parse,
                  std::optional<T>& out, const char* choices) {
  if (text.empty()) return true;
  const auto value = parse(text);
  if (!value) {
    std::cerr << "digfleet synth: " << flag << ": unknown value '" << text << "' (" << choices
              << ")\n";
    return false;
  }
  out = *value;
  return true;
}

int run_synth(SynthArguments& a) {
  synth::DatasetOptions& o = a.options;
  const auto split = synth::parse_split(a.split);
  if (!split) {
    std::cerr << "digfleet synth: --split: unknown value '" << a.split
              << "' (train, val or test)\n";
    return 2;
  }
  o.split = *split;
  constexpr const char* kLevels = "none, mild, moderate or severe";
  if (!parse_choice<synth::Environment>("--environment", a.environment, synth::parse_environment,
                                        o.environment,
                                        "indoor-room, corridor, street, park or parking-lot") ||
      !parse_choice<synth::Lighting>(
          "--lighting", a.lighting, synth::parse_lighting, o.lighting,
          "indoor-controlled, bright-sunlight, overcast or sudden-change") ||
      !parse_choice<synth::Level>("--clutter", a.clutter, synth::parse_level, o.clutter, kLevels) ||
      !parse_choice<synth::Level>("--degradation", a.degradation, synth::parse_level, o.degradation,
                                  kLevels) ||
      !parse_choice<synth::Level>("--sensor", a.sensor, synth::parse_level, o.sensor, kLevels) ||
      !parse_choice<synth::Gesture>("--gesture", a.gesture, synth::parse_gesture, o.gesture,
                                    "a class name such as go-back or thumbs-up")) {
    return 2;
  }
  if (!a.preview.empty()) {
    // Checked before anything is rendered: a preview that cannot be written must not leave a
    // dataset.
    std::error_code ec;
    std::filesystem::path parent = std::filesystem::absolute(a.preview, ec).parent_path();
    while (!parent.empty() && !std::filesystem::exists(parent, ec)) parent = parent.parent_path();
    if (parent.empty() || !std::filesystem::is_directory(parent, ec) ||
        std::filesystem::is_directory(a.preview, ec)) {
      std::cerr << "digfleet synth: --preview " << a.preview
                << ": cannot be written (not under a folder)\n";
      return 2;
    }
  }
  if (!a.no_mocap && !a.mocap.empty()) {
    std::error_code ec;
    if (std::filesystem::is_directory(a.mocap, ec)) {
      o.mocap_dir = a.mocap;
    } else if (a.mocap != DIGFLEET_DEFAULT_MOCAP_DIR) {
      std::cerr << "digfleet synth: --mocap " << a.mocap << ": folder not found\n";
      return 2;
    } else {
      spdlog::warn("mocap folder {} not found: null walking clips use a procedural gait", a.mocap);
    }
  }
  if (a.poses_only) {
    // A dataset written before the generator wrote its poses: the videos stay as they are.
    if (Status status = synth::write_dataset_poses(o); !status) {
      std::cerr << "digfleet synth: --poses-only: " << status.error().message << '\n';
      return 1;
    }
    if (!a.quiet) spdlog::info("wrote {}", (o.out / "poses.f32").string());
    return 0;
  }
  if (Status status = synth::validate_dataset_options(o); !status) {
    std::cerr << "digfleet synth: " << status.error().message << '\n';
    return 2;
  }
  auto summary = synth::write_dataset(o, ProgressPrinter("synth", a.quiet));
  if (!summary) {
    std::cerr << "digfleet synth: " << summary.error().message << '\n';
    return 1;
  }
  if (!a.quiet) {
    spdlog::info("wrote {} clip{} ({} frames, {:.1f} MB) to {} in {:.1f} s ({:.2f} clips/s)",
                 summary->clips, summary->clips == 1 ? "" : "s", summary->frames,
                 summary->bytes / 1e6, summary->manifest.string(), summary->seconds,
                 summary->clips / std::max(summary->seconds, 1e-9));
  }
  if (!a.preview.empty()) {
    synth::PreviewOptions preview;
    preview.seed = o.seed;
    preview.mocap_dir = o.mocap_dir;
    if (Status status = synth::write_preview(a.preview, preview); !status) {
      std::cerr << "digfleet synth: " << status.error().message << '\n';
      return 1;
    }
    if (!a.quiet) spdlog::info("preview written to {}", a.preview);
  }
  return 0;
}

}  // namespace

Action add_synth_command(CLI::App& app) {
  auto args = std::make_shared<SynthArguments>();
  synth::DatasetOptions& o = args->options;
  CLI::App* cmd =
      app.add_subcommand("synth", "Write a synthetic hyper-range gesture video dataset");
  cmd->add_option("--out", o.out, "Output folder (must be empty unless --force)")->required();
  cmd->add_option("--clips", o.clips, "Number of clips (isolated) or sequences (with --sequence)")
      ->required();
  cmd->add_option("--seed", o.seed, "Dataset seed (>= 0); same seed, same bytes")
      ->required()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--split", args->split, "train, val or test: disjoint performers and scenes")
      ->capture_default_str();
  cmd->add_option("--min-distance", o.min_distance_m, "Nearest performer distance (m)")
      ->capture_default_str();
  cmd->add_option("--max-distance", o.max_distance_m, "Farthest performer distance (m), up to 80")
      ->capture_default_str();
  cmd->add_option("--sequence", o.sequence_length,
                  "Write sequences of K = 3..5 gestures with null gaps");
  cmd->add_option("--cut-frames", o.cut_frames,
                  "With --sequence: write one window of N frames cut at a random point of each "
                  "sequence, labelled as a stream should read it");
  cmd->add_option("--gesture", args->gesture, "Only this class (isolated clips)");
  cmd->add_option("--environment", args->environment,
                  "indoor-room, corridor, street, park or parking-lot");
  cmd->add_option("--lighting", args->lighting,
                  "indoor-controlled, bright-sunlight, overcast or sudden-change");
  cmd->add_option("--clutter", args->clutter,
                  "Clutter and interference: none, mild, moderate or severe");
  cmd->add_option("--degradation", args->degradation,
                  "Fog and blur: none, mild, moderate or severe");
  cmd->add_option("--sensor", args->sensor,
                  "Sensor noise and compression: none, mild, moderate or severe");
  cmd->add_option("--mocap", args->mocap, "Folder of BVH walking captures for null clips")
      ->capture_default_str();
  cmd->add_flag("--no-mocap", args->no_mocap, "Use the procedural gait for walking null clips");
  cmd->add_option("--threads", o.threads,
                  "Clips rendered in parallel (output does not depend on it)")
      ->capture_default_str();
  cmd->add_option("--jpeg-quality", o.jpeg_quality, "MJPEG quality of the written videos")
      ->capture_default_str();
  cmd->add_option("--width", o.intrinsics.width_px, "Image width (px)")->capture_default_str();
  cmd->add_option("--height", o.intrinsics.height_px, "Image height (px)")->capture_default_str();
  cmd->add_option("--hfov", o.intrinsics.horizontal_fov_deg, "Horizontal field of view (degrees)")
      ->capture_default_str();
  cmd->add_option("--fps", o.fps, "Frame rate")->capture_default_str();
  cmd->add_option("--frames", o.frames, "Frames per isolated clip")->capture_default_str();
  cmd->add_option("--preview", args->preview,
                  "Also write a contact sheet PNG: every class at 3, 10, 20, 30 m");
  cmd->add_flag("--force", o.force, "Write into a non-empty output folder");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  cmd->add_flag("--poses-only", args->poses_only,
                "Write only the ground-truth poses (poses.f32) of the dataset already in --out, "
                "planned from the same options");
  return [args] { return run_synth(*args); };
}

}  // namespace digfleet::app
