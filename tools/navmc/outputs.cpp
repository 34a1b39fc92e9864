// Output files of the commands (outputs.hpp).

#include "outputs.hpp"

#include <unistd.h>

#include "core/error.hpp"
#include "engine/io/durable.hpp"

namespace navmc::cli {

void refuse_output_over_input(const std::filesystem::path& out, const std::string& option,
                              const std::vector<std::filesystem::path>& inputs) {
  std::error_code ec;
  if (!std::filesystem::exists(out, ec)) return;
  for (const std::filesystem::path& in : inputs) {
    if (std::filesystem::equivalent(out, in, ec) && !ec) {
      throw ConfigError(option, out.string(),
                        "is the input " + in.string() + " of this command: write the output to another file");
    }
  }
}

PendingOutput::PendingOutput(std::filesystem::path out, const std::string& option, bool overwrite)
    : out_(std::move(out)) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(out_, ec)) {
    throw ConfigError(option, out_.string(), "exists: pass --overwrite to replace it");
  }
  if (std::filesystem::is_directory(out_, ec)) throw ConfigError(option, out_.string(), "is a folder");
  if (out_.has_parent_path()) std::filesystem::create_directories(out_.parent_path());
  tmp_ = out_;
  tmp_ += ".tmp-" + std::to_string(::getpid());
}

PendingOutput::~PendingOutput() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void PendingOutput::commit() {
  io::durable_rename(tmp_, out_);
  committed_ = true;
}

}  // namespace navmc::cli
