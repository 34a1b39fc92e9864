#include "engine/io/durable.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace navmc::io {
namespace {

using Crc32c = boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true>;

[[noreturn]] void fail_errno(const std::string& what, const std::filesystem::path& path, int err) {
  throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(err));
}

/// A descriptor closed on scope exit.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::uint32_t crc32c(const void* data, std::size_t size) {
  Crc32c crc;
  crc.process_bytes(data, size);
  return crc.checksum();
}

std::uint32_t crc32c_of_file(const std::filesystem::path& path) {
  const Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) fail_errno("cannot open to check it", path, errno);
  Crc32c crc;
  std::vector<char> buf(std::size_t{1} << 20);
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_errno("cannot read to check it", path, errno);
    }
    if (n == 0) break;
    crc.process_bytes(buf.data(), static_cast<std::size_t>(n));
  }
  return crc.checksum();
}

void sync_path(const std::filesystem::path& path) {
  const Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) fail_errno("cannot open to sync it", path, errno);
  if (::fsync(fd.get()) != 0 && errno != EINVAL) fail_errno("fsync failed", path, errno);  // EINVAL: no sync here
}

void durable_rename(const std::filesystem::path& from, const std::filesystem::path& to) {
  sync_path(from);
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int err = errno;
    throw std::runtime_error(from.string() + ": cannot rename to " + to.string() + ": " + std::strerror(err));
  }
  const std::filesystem::path dir = to.has_parent_path() ? to.parent_path() : std::filesystem::path(".");
  sync_path(dir);
}

bool folder_locked(const std::filesystem::path& folder, std::string* holder) {
  const std::filesystem::path file = folder / "lock";
  const Fd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) return false;
  if (::flock(fd.get(), LOCK_SH | LOCK_NB) == 0) {
    ::flock(fd.get(), LOCK_UN);
    return false;
  }
  if (holder) {
    std::array<char, 256> text{};
    const ssize_t n = ::pread(fd.get(), text.data(), text.size() - 1, 0);
    *holder = n > 0 ? std::string(text.data(), static_cast<std::size_t>(n)) : std::string("another process");
    while (!holder->empty() && (holder->back() == '\n' || holder->back() == ' ')) holder->pop_back();
  }
  return true;
}

std::optional<FolderLock> FolderLock::try_lock(const std::filesystem::path& folder, std::string& holder) {
  const std::filesystem::path file = folder / "lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) fail_errno("cannot open the lock file", file, errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::array<char, 256> text{};
    const ssize_t n = ::pread(fd, text.data(), text.size() - 1, 0);
    ::close(fd);
    if (err != EWOULDBLOCK) fail_errno("cannot lock", file, err);
    holder = n > 0 ? std::string(text.data(), static_cast<std::size_t>(n)) : std::string("another process");
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    return std::nullopt;
  }
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  const std::string me = "pid " + std::to_string(::getpid()) + (host[0] ? std::string(" on ") + host.data() : "") + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, me.data(), me.size(), 0);
  }
  return FolderLock(fd, folder);
}

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(other.fd_), folder_(std::move(other.folder_)) {
  other.fd_ = -1;
}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = other.fd_;
    folder_ = std::move(other.folder_);
    other.fd_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() { release(); }

void FolderLock::release() noexcept {
  if (fd_ >= 0) {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace navmc::io
