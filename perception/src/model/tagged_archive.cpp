#include "model/tagged_archive.hpp"

namespace digfleet::perception::model {
namespace {

constexpr const char* kFormatKey = "digfleet/format";
constexpr const char* kConfigKey = "digfleet/config";

}  // namespace

std::string first_line(const std::string& message) {
  return message.substr(0, message.find('\n'));
}

Status save_tagged_archive(torch::serialize::OutputArchive& archive, const std::string& format,
                           const std::string& config_json, const std::filesystem::path& file) {
  try {
    archive.write(kFormatKey, c10::IValue(format));
    archive.write(kConfigKey, c10::IValue(config_json));
    const std::filesystem::path partial = file.string() + ".partial";
    archive.save_to(partial.string());
    std::error_code ec;
    std::filesystem::rename(partial, file, ec);
    if (ec) return Error{file.string() + ": " + ec.message()};
    return Status::success();
  } catch (const std::exception& e) {
    return Error{file.string() + ": cannot write the model: " + first_line(e.what())};
  }
}

Result<std::string> load_tagged_archive(torch::serialize::InputArchive& archive,
                                        const std::filesystem::path& file,
                                        const std::string& format, const std::string& what) {
  archive.load_from(file.string());
  c10::IValue tag;
  if (!archive.try_read(kFormatKey, tag) || !tag.isString() || tag.toStringRef() != format) {
    return Error{file.string() + ": not a " + what + " file (no " + format + " tag)"};
  }
  c10::IValue config_text;
  if (!archive.try_read(kConfigKey, config_text) || !config_text.isString()) {
    return Error{file.string() + ": the model file has no configuration"};
  }
  return config_text.toStringRef();
}

}  // namespace digfleet::perception::model
