// Reading a user's HDF5 file in a separate process first.
//
// libhdf5 (1.10.8, Debian 12) trusts the parts of a file that carry no checksum — the v1
// B-trees of chunked datasets and the global heap of variable-length strings — and a file
// damaged there (bit rot, a disk fault, a hand edit) can crash the library (a SIGSEGV under
// H5Literate was seen) or send it into an endless loop (H5HG_read under H5Aread). Neither is
// an error navmc could catch. The probe walks the whole file the way the readers will — every
// link, object and attribute, the chunk index of every dataset, the data of the small ones
// and of every variable-length one — in a forked child, and refuses the file (an Hdf5Error
// that is a read error: exit 2) when the child crashed or made no progress for `stall_s`.
// A walk that ends in an HDF5 error lets the file through: the reader in this process says
// what is wrong with it, in its own words.
#pragma once

#include <filesystem>

namespace navmc::io {

/// Whether File::open_read_only and File::open_read_write probe an existing file first, once
/// per file version (device, inode, size, modification and change times) and process.
struct ReadProbe {
  bool enabled = false;
  double stall_s = 10.0;  ///< longest time the child may go without reaching a new object
};

/// Process-wide; navmc enables it for every command (not for the ranks of an MPI campaign:
/// fork under MPI is not portable). Off by default, so a library user decides.
void set_read_probe(const ReadProbe& p);
ReadProbe read_probe();

/// Probes `path` now (whatever read_probe() says) with the given stall limit. Throws
/// Hdf5Error{path, object, "open file read-only", why} naming the object the child was at.
void probe_file(const std::filesystem::path& path, double stall_s);

/// Probes `path` if read_probe() is enabled and this version of it has not passed yet.
void probe_if_enabled(const std::filesystem::path& path);

/// Forgets which files passed (a fuzzer that rewrites one path within a clock tick).
void forget_probed_files();

}  // namespace navmc::io
