#pragma once
// Model files of this library: a torch archive tagged with its format and carrying its
// configuration as JSON text. Private: includes torch.

#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "digfleet/core/result.hpp"

namespace digfleet::perception::model {

// libtorch's messages carry a C++ backtrace after the first line; keep the first line.
std::string first_line(const std::string& message);

// Tags the archive with `format` and `config_json`, then writes it beside `file` and renames it,
// so that an interrupted save never leaves a truncated model behind.
Status save_tagged_archive(torch::serialize::OutputArchive& archive, const std::string& format,
                           const std::string& config_json, const std::filesystem::path& file);

// Reads `file` into `archive` and returns its configuration text. A file without the format tag
// is "not a <what> file"; torch's own failures (a wrong or truncated file) throw as before.
Result<std::string> load_tagged_archive(torch::serialize::InputArchive& archive,
                                        const std::filesystem::path& file,
                                        const std::string& format, const std::string& what);

}  // namespace digfleet::perception::model
