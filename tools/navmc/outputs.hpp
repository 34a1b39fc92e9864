#pragma once
// The rules every command's output file follows: it never replaces one of the command's own
// inputs, and it appears only whole (written under a temporary name beside it and renamed
// when the command has succeeded), so a command that fails leaves nothing that looks complete.

#include <filesystem>
#include <string>
#include <vector>

namespace navmc::cli {

/// Throws ConfigError(`option`, out) if `out` is the same file as one of `inputs` (an
/// existing file compared by identity, so another spelling, a symlink or a hard link of the
/// input is refused too).
void refuse_output_over_input(const std::filesystem::path& out, const std::string& option,
                              const std::vector<std::filesystem::path>& inputs);

/// An output file under construction: path() is a temporary name in the output's folder;
/// commit() renames it onto the output (durably); destruction without commit() removes it.
/// The output's existence is checked at construction (ConfigError naming `option` unless
/// `overwrite`).
class PendingOutput {
 public:
  PendingOutput(std::filesystem::path out, const std::string& option, bool overwrite);
  PendingOutput(const PendingOutput&) = delete;
  PendingOutput& operator=(const PendingOutput&) = delete;
  ~PendingOutput();
  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& output() const { return out_; }
  void commit();

 private:
  std::filesystem::path out_, tmp_;
  bool committed_ = false;
};

}  // namespace navmc::cli
