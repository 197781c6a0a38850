#pragma once
// A test double for the recognizer: it reads the gesture the nearest visible person is making
// from the world (never from pixels), so that tests of the chain after perception (fusion,
// segmentation, grammar, fleet, outcome checks) are exact and fast. Only tests use it; the
// runner's default and `digfleet run` use DiG-Net on the rendered frames.

#include <memory>

#include "digfleet/scenarios/runner.hpp"

namespace digfleet::scenarios::testing {

class OracleRecognizer final : public WindowRecognizer {
 public:
  explicit OracleRecognizer(int stride = 4, int lag_frames = 8)
      : stride_(stride), lag_(lag_frames) {}
  std::optional<perception::WindowScores> push(const sim2d::CameraFrame& frame,
                                               const sim2d::World& world) override {
    ++frames_;
    if (frames_ < lag_ || frames_ % stride_ != 0) return std::nullopt;
    const sim2d::PersonObservation* nearest = nullptr;
    for (const auto& o : frame.observations) {
      if (o.visible() && (!nearest || o.distance_m < nearest->distance_m)) nearest = &o;
    }
    perception::WindowScores w;
    w.time_s = frame.time_s;
    if (!nearest) return w;
    const int gesture = static_cast<int>(world.person(nearest->person)->gesture);
    for (auto& p : w.probabilities) p = 0.1 / 12;
    w.probabilities[static_cast<std::size_t>(gesture)] = 0.9;
    w.label = gesture;
    w.confidence = 0.9;
    w.person_found = true;
    w.distance_m = nearest->distance_m;
    return w;
  }

 private:
  int stride_, lag_, frames_ = 0;
};

inline RecognizerFactory oracle_factory() {
  return [](const std::string&) -> Result<std::unique_ptr<WindowRecognizer>> {
    return std::unique_ptr<WindowRecognizer>(std::make_unique<OracleRecognizer>());
  };
}

}  // namespace digfleet::scenarios::testing
