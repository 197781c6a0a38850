#pragma once
// The tiny classifier configuration the model tests share: 4 frames of 32 px, narrow layers.

#include <string>

#include "digfleet/perception/gesture_model.hpp"

namespace digfleet::perception::testing_support {

inline ModelConfig tiny_model_config(const std::string& architecture = "dignet") {
  ModelConfig c;
  c.architecture = architecture;
  c.frames = 4;
  c.size = 32;
  c.stem_channels = 8;
  c.graph_channels = 16;
  c.heads = 2;
  c.laplacian_dims = 4;
  c.embedding = 16;
  c.dropout = 0.0;
  c.pose_network_width = 8;  // the pose route's
  return c;
}

}  // namespace digfleet::perception::testing_support
