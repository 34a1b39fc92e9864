#include "engine/io/probe.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <malloc.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "engine/io/hdf5.hpp"

namespace navmc::io {
namespace {

std::mutex& probe_mutex() {
  static std::mutex m;
  return m;
}

ReadProbe& setting() {
  static ReadProbe p;
  return p;
}

/// A file version: what changes when the file is rewritten (within the clock's resolution).
using FileVersion = std::tuple<dev_t, ino_t, off_t, long, long, long, long>;

std::set<FileVersion>& passed() {
  static std::set<FileVersion> s;
  return s;
}

bool version_of(const std::filesystem::path& path, FileVersion& v) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  v = {st.st_dev, st.st_ino, st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec, st.st_ctim.tv_sec, st.st_ctim.tv_nsec};
  return true;
}

// ---- The child's walk -------------------------------------------------------------------------

/// The largest value (attribute or dataset) the walk reads whole, and the largest numeric
/// dataset: numbers in the raw data cannot crash the library, the index and heaps above them can.
constexpr std::size_t kMaxItemBytes = std::size_t{16} << 20;
constexpr std::size_t kMaxNumericBytes = std::size_t{1} << 20;

struct Walk {
  int fd;
};

/// Tells the parent where the walk is (one line per step); ends the child if the parent is gone.
void report(const Walk& w, const std::string& where) {
  const std::string line = where + '\n';
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(w.fd, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(4);
    done += static_cast<std::size_t>(n);
  }
}

bool is_variable_length(hid_t type) {
  return H5Tis_variable_str(type) > 0 || H5Tdetect_class(type, H5T_VLEN) > 0;
}

/// Reads every element of an attribute or dataset in its native type (variable-length
/// values from the global heap, then reclaimed), if it fits the limits.
void read_whole(hid_t obj, bool attribute) {
  const Hid type(attribute ? H5Aget_type(obj) : H5Dget_type(obj));
  const Hid space(attribute ? H5Aget_space(obj) : H5Dget_space(obj));
  if (!type.valid() || !space.valid()) return;
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return;
  const Hid mem(H5Tget_native_type(type.get(), H5T_DIR_ASCEND));
  if (!mem.valid()) return;
  const std::size_t size = H5Tget_size(mem.get());
  const bool vlen = is_variable_length(mem.get());
  const std::size_t limit = vlen || H5Tget_class(mem.get()) == H5T_STRING ? kMaxItemBytes : kMaxNumericBytes;
  if (size == 0 || static_cast<std::size_t>(n) > limit / size) return;
  std::vector<unsigned char> buf(static_cast<std::size_t>(n) * size, 0);
  const herr_t r = attribute ? H5Aread(obj, mem.get(), buf.data())
                             : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  if (r >= 0 && vlen) {
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(mem.get(), space.get(), H5P_DEFAULT, buf.data());
#else
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, buf.data());
#endif
  }
}

struct AttributeWalk {
  const Walk* walk;
  const std::string* object;
};

herr_t visit_attribute(hid_t obj, const char* name, const H5A_info_t*, void* op) {
  const AttributeWalk& a = *static_cast<AttributeWalk*>(op);
  report(*a.walk, *a.object + " (attribute " + name + ")");
  const Hid attr(H5Aopen(obj, name, H5P_DEFAULT));
  if (attr.valid()) read_whole(attr.get(), true);
  return 0;
}

/// An object's address in the file, for the walk to visit each once (links may loop).
bool address_of(hid_t obj, haddr_t& addr) {
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info;
  if (H5Oget_info3(obj, &info, H5O_INFO_BASIC) < 0) return false;
  static_assert(sizeof(info.token) >= sizeof(haddr_t));
  std::memcpy(&addr, &info.token, sizeof addr);
#else
  H5O_info_t info;
  if (H5Oget_info2(obj, &info, H5O_INFO_BASIC) < 0) return false;
  addr = info.addr;
#endif
  return true;
}

struct Link {
  std::string name;
  bool hard;
};

herr_t collect_link(hid_t, const char* name, const H5L_info_t* info, void* op) {
  static_cast<std::vector<Link>*>(op)->push_back({name, info->type == H5L_TYPE_HARD});
  return 0;
}

/// One object (a group, a dataset, a named type) and, for a group, everything below it, in
/// the order and by the calls the readers use (links and attributes by name, increasing).
/// An HDF5 error skips what it concerns and the walk goes on: the crash may lie further on.
void walk_object(const Walk& w, std::set<haddr_t>& seen, hid_t obj, const std::string& path) {
  report(w, path);
  if (haddr_t addr = 0; address_of(obj, addr) && !seen.insert(addr).second) return;
  AttributeWalk a{&w, &path};
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, visit_attribute, &a);
  const H5I_type_t type = H5Iget_type(obj);
  if (type == H5I_DATASET) {
#if H5_VERSION_GE(1, 10, 5)
    const Hid dcpl(H5Dget_create_plist(obj));
    if (dcpl.valid() && H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
      report(w, path + " (chunk index)");
      hsize_t chunks = 0;
      H5Dget_num_chunks(obj, H5S_ALL, &chunks);
    }
#endif
    report(w, path + " (data)");
    read_whole(obj, false);
    return;
  }
  if (type != H5I_GROUP && type != H5I_FILE) return;
  std::vector<Link> links;
  report(w, path + " (links)");
  H5Literate(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_link, &links);
  for (const Link& l : links) {
    const std::string child = (path == "/" ? "/" : path + "/") + l.name;
    report(w, child);
    if (!l.hard) continue;  // soft and external links: not followed (a soft one's target is walked itself)
    const Hid o(H5Oopen(obj, l.name.c_str(), H5P_DEFAULT));
    if (o.valid()) walk_object(w, seen, o.get(), child);
  }
}

/// The child's walk: returns when it is over; exits 3 if HDF5 refused to open the file (the
/// reader will say why).
void child_walk(const std::filesystem::path& path, int fd) {
  // What the C library prints as it aborts ("free(): invalid pointer") is the probe's
  // business: the parent says what happened, in its own words.
  if (const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC); null >= 0) {
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
  }
  // Memory the library reads before writing it (libhdf5 1.10.8 frees a link table it never
  // filled after a failed checksum of a B-tree node) holds a set pattern, not what the
  // parent's heap or the library's free lists happened to hold: such a read crashes the walk
  // every time, not sometimes. So: no free lists, and every allocation filled.
  ::mallopt(M_PERTURB, 0xa5);
  H5garbage_collect();
  H5set_free_list_limits(0, 0, 0, 0, 0, 0);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Walk w{fd};
  report(w, "/");
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
  // The readers' lock (File::open_read_only): a file a campaign is still writing is not read
  // mid-write here either; the open fails and the reader says the file is in use.
  H5Pset_file_locking(fapl, 1, 1);
#endif
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (file < 0) ::_exit(3);
  std::set<haddr_t> seen;
  walk_object(w, seen, file, "/");
}

/// The child never returns into the caller's code: an exception of the walk itself (memory)
/// ends it as a walk that could not finish (5), which lets the file through to the reader.
[[noreturn]] void child_main(const std::filesystem::path& path, int fd) noexcept {
  try {
    child_walk(path, fd);
  } catch (...) {
    ::_exit(5);
  }
  ::_exit(0);
}

std::string signal_name(int sig) {
  const char* s = ::sigabbrev_np(sig);
  return s ? std::string("SIG") + s : "signal " + std::to_string(sig);
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

}  // namespace

void set_read_probe(const ReadProbe& p) {
  const std::lock_guard lock(probe_mutex());
  setting() = p;
}

ReadProbe read_probe() {
  const std::lock_guard lock(probe_mutex());
  return setting();
}

void forget_probed_files() {
  const std::lock_guard lock(probe_mutex());
  passed().clear();
}

void probe_file(const std::filesystem::path& path, double stall_s) {
  const std::string file = path.string();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;  // no probe possible: the reader reads as before
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return;
  }
  if (child == 0) {
    ::close(fds[0]);
    ::signal(SIGPIPE, SIG_IGN);
    child_main(path, fds[1]);
  }
  ::close(fds[1]);
  std::string where = "/", pending;
  bool stalled = false;
  const int stall_ms = static_cast<int>(std::min(std::ceil(stall_s * 1000.0), 2.0e9));
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, stall_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      stalled = true;
      break;
    }
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child has ended
    pending.append(buf, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl; (nl = pending.find('\n', start)) != std::string::npos; start = nl + 1) {
      where = pending.substr(start, nl - start);
    }
    pending.erase(0, start);
  }
  ::close(fds[0]);
  if (stalled) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (stalled) {
    throw Hdf5Error(file, where, "open file read-only",
                    "the file is damaged: reading this object made no progress for " + seconds_text(stall_s) +
                        " s (the HDF5 library in a loop), in the process navmc reads a file with first; the "
                        "file was not read (on a file system that slow, raise the limit with "
                        "NAVMC_HDF5_PROBE_STALL_S)");
  }
  // The child ends with 0 (walked), 3 (HDF5 refused the file), 4 (the parent went away) or 5
  // (the walk ran out of memory); anything else is a crash: a signal, or the exit status of a
  // sanitizer's report.
  const bool signalled = WIFSIGNALED(status);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 0;
  if (signalled || (code != 0 && code != 3 && code != 4 && code != 5)) {
    throw Hdf5Error(file, where, "open file read-only",
                    "the file is damaged: reading this object crashed the HDF5 library (" +
                        (signalled ? signal_name(WTERMSIG(status))
                                   : "exit status " + std::to_string(code)) +
                        ") in the process navmc reads a file with first; the file was not read");
  }
}

void probe_if_enabled(const std::filesystem::path& path) {
  ReadProbe p;
  FileVersion v;
  {
    const std::lock_guard lock(probe_mutex());
    p = setting();
    if (!p.enabled || !version_of(path, v) || passed().contains(v)) return;
  }
  probe_file(path, p.stall_s);
  const std::lock_guard lock(probe_mutex());
  passed().insert(v);
}

}  // namespace navmc::io
