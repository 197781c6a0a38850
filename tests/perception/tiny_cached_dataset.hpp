#pragma once
// The cached dataset the training tests share.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>

#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/synth/dataset.hpp"
#include "test_support.hpp"

namespace digfleet::perception::testing_support {

// 13 clean clips (one per class) at 4-8 m, 160x120, cached as 4 frames of 32 px: the data of the
// training tests. Returns the dataset folder (empty after a failed assertion).
inline std::filesystem::path write_tiny_cached_dataset(const TempDir& dir, std::uint64_t seed,
                                                       bool poses = false) {
  const synth::DatasetOptions o =
      testing_support::clean_near_dataset(dir.path() / "data", 13, seed);
  if (auto written = synth::write_dataset(o); !written) {
    ADD_FAILURE() << written.error().message;
    return {};
  }
  CacheOptions cache;
  cache.data = o.out;
  cache.front_end.selection.frames = 4;
  cache.front_end.tensor.crop.size_px = 32;
  cache.threads = 2;
  cache.poses = poses;
  if (auto built = build_cache(cache); !built) {
    ADD_FAILURE() << built.error().message;
    return {};
  }
  return o.out;
}

}  // namespace digfleet::perception::testing_support
