/// @file text_file.cpp

#include "core/text_file.hpp"

#include <cstdio>
#include <memory>
#include <system_error>

#include "core/error.hpp"

namespace navmc {

std::string format_bytes(double bytes) {
  const char* units[] = {"bytes", "kiB", "MiB", "GiB", "TiB", "PiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 5) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, bytes == static_cast<double>(static_cast<long long>(bytes)) ? "%.0f %s" : "%.3g %s",
                bytes, units[u]);
  return buf;
}

std::string read_text_file(const std::filesystem::path& path, const std::string& name, std::size_t max_bytes,
                           std::string_view what) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw DataFileError(name, 0, "cannot open the file (no such file)");
  if (std::filesystem::is_directory(st)) throw DataFileError(name, 0, "is a folder, not " + std::string(what));
  if (!std::filesystem::is_regular_file(st)) {
    throw DataFileError(name, 0, "is not a regular file (a device, FIFO or socket) and cannot be " + std::string(what));
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  const std::string limit = "larger than the " + format_bytes(static_cast<double>(max_bytes)) + " navmc reads of " +
                            std::string(what);
  if (!ec && size > max_bytes) {
    throw DataFileError(name, 0, "is " + format_bytes(static_cast<double>(size)) + ", " + limit);
  }
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw DataFileError(name, 0, "cannot open the file");
  std::string text;
  text.reserve(ec ? 0 : static_cast<std::size_t>(size));
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
    text.append(buf, n);
    if (text.size() > max_bytes) throw DataFileError(name, 0, "grew while read, " + limit);
    if (n < sizeof buf) break;
  }
  if (std::ferror(f.get())) throw DataFileError(name, 0, "cannot read the file");
  return text;
}

}  // namespace navmc
