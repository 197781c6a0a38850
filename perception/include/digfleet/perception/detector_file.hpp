#pragma once
// A hyper-range person detector's model file, loaded once, and a factory that makes one detector
// per robot or thread from it: `range` models are .yml files (range_detector.hpp), `cnn` models
// are .pt files (cnn_detector.hpp).

#include <filesystem>
#include <functional>
#include <memory>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception {

using DetectorFactory = std::function<std::unique_ptr<PersonDetector>()>;

// The kind follows the extension (.yml or .yaml: range; .pt: cnn); a missing or unreadable file,
// or another extension, is an error that names the file.
Result<DetectorFactory> load_detector_file(const std::filesystem::path& file);

}  // namespace digfleet::perception
