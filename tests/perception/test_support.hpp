#pragma once
// Shared helpers for the perception tests: temporary folders and small generated clips.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../support/temp_dir.hpp"
#include "digfleet/synth/dataset.hpp"

namespace digfleet::perception::testing_support {

// A temporary folder for one test (tests/support/temp_dir.hpp).
class TempDir : public digfleet::testing_support::TempDir {
 public:
  TempDir() : digfleet::testing_support::TempDir("digfleet-perception-") {}
};

// Writes `clips` generated clips (160x120 unless told) and returns the dataset folder.
inline std::filesystem::path write_clips(const std::filesystem::path& dir, int clips, int frames,
                                         int width = 160, int height = 120) {
  synth::DatasetOptions o;
  o.out = dir / "data";
  o.clips = clips;
  o.seed = 4;
  o.frames = frames;
  o.intrinsics.width_px = width;
  o.intrinsics.height_px = height;
  auto summary = synth::write_dataset(o);
  EXPECT_TRUE(summary.ok()) << (summary ? "" : summary.error().message);
  return o.out;
}

// The training tests' data: `clips` clean clips (no clutter, degradation or sensor noise) at
// 4-8 m, 160x120, 42 frames each, the classes in turn.
inline synth::DatasetOptions clean_near_dataset(const std::filesystem::path& out, int clips,
                                                std::uint64_t seed) {
  synth::DatasetOptions o;
  o.out = out;
  o.clips = clips;
  o.seed = seed;
  o.frames = 42;
  o.min_distance_m = 4;
  o.max_distance_m = 8;
  o.intrinsics.width_px = 160;
  o.intrinsics.height_px = 120;
  o.clutter = o.degradation = o.sensor = synth::Level::kNone;
  return o;
}

}  // namespace digfleet::perception::testing_support
