#pragma once
/// @file text_file.hpp
/// Reading an input file whole, under a size contract checked before any byte is read: a
/// regular file (never a device, FIFO or folder, which can be endless), of at most `max_bytes`
/// (checked again while reading, for a file that grows). Every refusal is a DataFileError
/// naming the file.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace navmc {

/// Size limits of the text inputs (bytes). A day of multi-GNSS broadcast records is under
/// 10 MiB and a week of 5-minute SP3 orbits under 20 MiB; a campaign file is a few kB.
inline constexpr std::size_t kMaxCampaignFileBytes = std::size_t{4} << 20;
inline constexpr std::size_t kMaxOrbitFileBytes = std::size_t{256} << 20;

/// The whole of `path`; throws DataFileError(`name`, 0, …) if it is not a regular file, is
/// larger than `max_bytes` (the message gives the limit and `what` the file is), or cannot be
/// read. `name` is what errors show (normally the path as the user gave it).
std::string read_text_file(const std::filesystem::path& path, const std::string& name, std::size_t max_bytes,
                           std::string_view what);

/// "4 MiB", "256 MiB", "1.5 GiB": a byte count for messages.
std::string format_bytes(double bytes);

}  // namespace navmc
