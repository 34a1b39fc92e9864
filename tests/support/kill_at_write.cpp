// An LD_PRELOAD shim for crash-consistency tests: counts the calls that change files (write,
// pwrite, writev, pwritev, ftruncate, fsync, fdatasync, rename) made on regular files and
// folders, and kills the process with SIGKILL just before the K-th one, as a power cut or
// kill -9 at that instant would. Writes to terminals and pipes (progress, errors) are not
// counted.
//
//   NAVMC_KILL_AT_WRITE=K     kill just before the K-th counted call (1-based)
//   NAVMC_KILL_TORN=1         ...after writing the first half of it (a torn write)
//   NAVMC_COUNT_WRITES=FILE   write the number of counted calls to FILE at exit
//
// usage: LD_PRELOAD=libnavmc_kill_at_write.so NAVMC_KILL_AT_WRITE=120 navmc run ...
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace {

std::atomic<long> g_count{0};

long env_long(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atol(v) : 0;
}

bool counted_fd(int fd) {
  struct stat st;
  return fstat(fd, &st) == 0 && (S_ISREG(st.st_mode) || S_ISDIR(st.st_mode));
}

/// Counts one call; true if the process must die at it.
bool due() {
  static const long kill_at = env_long("NAVMC_KILL_AT_WRITE");
  const long n = ++g_count;
  return kill_at > 0 && n == kill_at;
}

bool torn() {
  static const bool t = env_long("NAVMC_KILL_TORN") != 0;
  return t;
}

[[noreturn]] void die() {
  kill(getpid(), SIGKILL);
  for (;;) pause();
}

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

struct Reporter {
  ~Reporter() {
    if (const char* path = std::getenv("NAVMC_COUNT_WRITES")) {
      if (FILE* f = std::fopen(path, "w")) {
        std::fprintf(f, "%ld\n", g_count.load());
        std::fclose(f);
      }
    }
  }
} g_reporter;

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buf, size_t n) {
  static auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  if (counted_fd(fd) && due()) {
    if (torn() && n > 1) real(fd, buf, n / 2);
    die();
  }
  return real(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  if (counted_fd(fd) && due()) {
    if (torn() && n > 1) real(fd, buf, n / 2, off);
    die();
  }
  return real(fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off64_t off) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  if (counted_fd(fd) && due()) {
    if (torn() && n > 1) real(fd, buf, n / 2, off);
    die();
  }
  return real(fd, buf, n, off);
}

ssize_t writev(int fd, const struct iovec* iov, int cnt) {
  static auto real = next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  if (counted_fd(fd) && due()) die();
  return real(fd, iov, cnt);
}

ssize_t pwritev(int fd, const struct iovec* iov, int cnt, off_t off) {
  static auto real = next<ssize_t (*)(int, const struct iovec*, int, off_t)>("pwritev");
  if (counted_fd(fd) && due()) die();
  return real(fd, iov, cnt, off);
}

int ftruncate(int fd, off_t len) {
  static auto real = next<int (*)(int, off_t)>("ftruncate");
  if (counted_fd(fd) && due()) die();
  return real(fd, len);
}

int ftruncate64(int fd, off64_t len) {
  static auto real = next<int (*)(int, off64_t)>("ftruncate64");
  if (counted_fd(fd) && due()) die();
  return real(fd, len);
}

int fsync(int fd) {
  static auto real = next<int (*)(int)>("fsync");
  if (counted_fd(fd) && due()) die();
  return real(fd);
}

int fdatasync(int fd) {
  static auto real = next<int (*)(int)>("fdatasync");
  if (counted_fd(fd) && due()) die();
  return real(fd);
}

int rename(const char* from, const char* to) {
  static auto real = next<int (*)(const char*, const char*)>("rename");
  if (due()) die();
  return real(from, to);
}

}  // extern "C"
