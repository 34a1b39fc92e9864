#pragma once
// Durable files: what the campaign writer needs so that a kill, a power cut or a full disk at
// any instant leaves every committed file whole (results.hpp, "Segments").
//   - a file is written under a temporary name, synced (fsync), renamed to its final name and
//     the directory synced, so the final name either does not exist or names the whole file
//     (rename is atomic on POSIX file systems);
//   - a committed file carries the CRC-32C of its bytes, so that a reader can tell a file that
//     was damaged afterwards (a bad sector, a truncating copy) from a whole one;
//   - one process at a time writes a results folder: an exclusive flock on a lock file in it.
// POSIX only (Linux): open/fsync/rename/flock.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace navmc::io {

/// The CRC-32C (Castagnoli, as iSCSI and ext4 use it) of a file's bytes. Throws
/// std::runtime_error naming the file if it cannot be read.
std::uint32_t crc32c_of_file(const std::filesystem::path& path);
/// The CRC-32C of a byte range (for tests and for checksums of data in memory).
std::uint32_t crc32c(const void* data, std::size_t size);

/// fsync of a file or a directory. Throws std::runtime_error naming it and errno's text.
void sync_path(const std::filesystem::path& path);
/// Syncs `from`, renames it to `to` (replacing `to` atomically if it exists) and syncs the
/// folder of `to`. Throws std::runtime_error naming both and errno's text.
void durable_rename(const std::filesystem::path& from, const std::filesystem::path& to);

/// True if a process holds `folder`'s FolderLock now (a campaign writing it); false if none
/// does or the folder has no lock file. Changes nothing. `holder` gets what the lock file says.
bool folder_locked(const std::filesystem::path& folder, std::string* holder = nullptr);

/// An exclusive lock on a folder: flock(LOCK_EX) on the file `lock` in it, held for the
/// object's lifetime (and released by the kernel if the process dies, so a killed campaign
/// never leaves a stale lock). The lock file holds the owner's pid and host for messages.
class FolderLock {
 public:
  /// Takes the lock without waiting; std::nullopt if another process holds it, with
  /// `holder` set to what the lock file says about it ("pid 1234 on node7").
  static std::optional<FolderLock> try_lock(const std::filesystem::path& folder, std::string& holder);
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();
  const std::filesystem::path& folder() const { return folder_; }
  /// Releases the lock now (before the folder is removed).
  void release() noexcept;

 private:
  FolderLock(int fd, std::filesystem::path folder) : fd_(fd), folder_(std::move(folder)) {}
  int fd_ = -1;
  std::filesystem::path folder_;
};

}  // namespace navmc::io
