#pragma once
// Thin RAII layer over the HDF5 C API: datasets of arithmetic arrays (1D, or
// n x k for vectors), scalar and string datasets, and atomic creation
// (write to "<path>.part", rename on commit; a file that was not committed is
// removed, so no truncated file is ever left under the final name).
//
// Failures: HDF5 prints nothing (its automatic printing is off); every
// failed call becomes one exception naming the file, the dataset or group and
// the reason, taken from HDF5's error stack (the system's errno text where a
// read or write of the file failed): IoError when writing, flushing, closing
// or renaming fails, InputError when a file read back is corrupt or not ours.
//
// Integrity: HDF5 1.10 format (checksummed superblock, object headers and
// chunk indexes); a dataset up to kCompactBytes inside its object header,
// a larger one in ~kChunkBytes chunks with Fletcher32 and its bytes' FNV-1a
// digest in an attribute (host/byte_digest.hpp: what Fletcher32 misses). A
// failed checksum or digest is an InputError naming file and dataset.
#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "byte_digest.hpp"
#include "errors.hpp"

namespace mixstress::h5 {

template <class X>
hid_t native_type() {
  if constexpr (std::is_same_v<X, double>) return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<X, float>) return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<X, std::int32_t>) return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<X, std::uint32_t>) return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<X, std::int64_t>) return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<X, std::uint64_t>) return H5T_NATIVE_UINT64;
  else static_assert(sizeof(X) == 0, "unsupported HDF5 element type");
}

// Compact datasets (in the checksummed object header) up to this size;
// larger ones in chunks of about kChunkBytes (Integrity, above).
inline constexpr std::size_t kCompactBytes = 16 * 1024;
// Strings (with their NUL) up to this size are compact: an object header
// holds at most 64 KiB.
inline constexpr std::size_t kCompactStringBytes = 60 * 1024;
inline constexpr std::size_t kChunkBytes = 1024 * 1024;

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() { close(); }
  // Closes now and returns HDF5's result. The id is given up before the
  // call: a failed close is never retried, because HDF5 may already have
  // freed the object behind it (a second close of a file whose close failed
  // crashes).
  herr_t close() {
    const hid_t id = id_;
    id_ = -1;
    return id >= 0 && close_ ? close_(id) : 0;
  }
  hid_t get() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

namespace detail {

// Called by every File function before its first HDF5 call.
inline void init() {
  // A file whose close failed (a full disk) stays in HDF5's table of open
  // ids although its structures were already freed; the library's own
  // termination at exit closes every open id and crashed on it (SIGSEGV in
  // H5F__close_cb from H5_term_library). Without the termination the
  // operating system reclaims the memory at exit. Effective only before the
  // library's first use: this is it, in every process that goes through
  // this layer.
  static const bool no_termination = [] {
    H5dont_atexit();
    return true;
  }();
  // The thread-safe library keeps the error stack, and whether it is
  // printed, per thread.
  thread_local const bool quiet = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)no_termination;
  (void)quiet;
}

// What went wrong in the HDF5 call that just failed, from its error stack
// (read before any other HDF5 call, which would clear it).
struct Failure {
  std::string reason;
  bool system = false;    // a read or write of the file failed: reason is the system's (errno's) text
  bool checksum = false;  // a checksum did not match: the file is corrupt
};

inline Failure last_failure() {
  const int saved_errno = errno;
  struct Walk {
    Failure f;
    std::string innermost;
  } w;
  auto visit = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    auto& walk = *static_cast<Walk*>(data);
    const std::string desc = e->desc ? e->desc : "";
    if (walk.innermost.empty()) walk.innermost = desc;
    // The sec2 driver's failed read/write/open: "..., errno = 28, error
    // message = 'No space left on device', ...".
    if (const auto at = desc.find("error message = '"); !walk.f.system && at != std::string::npos) {
      const auto from = at + std::strlen("error message = '"), to = desc.find('\'', from);
      walk.f.reason = desc.substr(from, to == std::string::npos ? std::string::npos : to - from);
      walk.f.system = true;
    }
    if (!walk.f.checksum && desc.find("checksum") != std::string::npos) {
      walk.f.checksum = true;
      if (!walk.f.system) walk.f.reason = desc;
    }
    return 0;
  };
  // Upward: from the innermost function, where the error was detected.
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &w);
  if (w.f.reason.empty())
    w.f.reason = !w.innermost.empty() ? w.innermost : saved_errno != 0 ? std::strerror(saved_errno) : "unknown HDF5 error";
  return w.f;
}

}  // namespace detail

class File {
 public:
  // Creates "<path>.part" for writing; commit() renames it to path.
  static File create(const std::string& path) {
    detail::init();
    File f;
    f.final_path_ = path;
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    // The 1.10 format (superblock 3, object header 2, fixed-array chunk
    // indexes): all its metadata is checksummed. Read by HDF5 >= 1.10
    // (h5py, ParaView).
    if (fapl.get() < 0 || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0)
      throw IoError("cannot create " + path + ".part: " + detail::last_failure().reason);
    const hid_t id = H5Fcreate((path + ".part").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
    if (id < 0) throw IoError("cannot create " + path + ".part: " + detail::last_failure().reason);
    f.part_path_ = path + ".part";
    f.file_ = Handle(id, H5Fclose);
    return f;
  }
  static File open(const std::string& path) {
    detail::init();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      if (ec) throw IoError("cannot open " + path + ": " + ec.message());
      throw InputError("file not found: " + path);
    }
    File f;
    f.final_path_ = path;
    f.file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (f.file_.get() < 0) {
      const detail::Failure why = detail::last_failure();
      if (why.checksum) throw InputError(path + ": its metadata fails its checksum: the file is corrupt (" + why.reason + ")");
      if (why.system) throw IoError("cannot open " + path + ": " + why.reason);
      throw InputError("not an HDF5 file, or a corrupt one: " + path + " (" + why.reason + ")");
    }
    return f;
  }
  File() = default;
  // A moved-from File owns nothing: its destructor must not remove the
  // .part the new owner writes.
  File(File&& o) noexcept
      : file_(std::move(o.file_)), final_path_(std::move(o.final_path_)), part_path_(std::move(o.part_path_)), committed_(o.committed_) {
    o.part_path_.clear();
  }
  File& operator=(File&& o) noexcept {
    if (this != &o) {
      discard();
      file_ = std::move(o.file_);
      final_path_ = std::move(o.final_path_);
      part_path_ = std::move(o.part_path_);
      committed_ = o.committed_;
      o.part_path_.clear();
    }
    return *this;
  }
  ~File() { discard(); }

  // Flushes, closes (each checked: on a full disk the close's metadata write
  // is what usually fails) and renames the .part to the final name. On any
  // failure: IoError, and neither file is left.
  void commit() {
    if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) write_failed("flush");  // the destructor discards the .part
    if (file_.close() < 0) {
      const std::string why = detail::last_failure().reason;
      discard();
      throw IoError("cannot close " + part_path_of(final_path_) + ": " + why);
    }
    std::error_code ec;
    std::filesystem::rename(part_path_, final_path_, ec);
    if (ec) {
      discard();
      throw IoError("cannot rename " + part_path_of(final_path_) + " to " + final_path_ + ": " + ec.message());
    }
    committed_ = true;
  }
  hid_t id() const { return file_.get(); }
  const std::string& path() const { return final_path_; }

  void group(const std::string& name) {
    Handle g(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (g.get() < 0 || g.close() < 0) write_failed("create group " + name + " in");
  }
  // The object `name` of `from` (a group with everything below it, or a
  // dataset, attributes and digests included) copied to the same path here.
  void copy_from(const File& from, const std::string& name) {
    if (H5Ocopy(from.id(), name.c_str(), id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
      write_failed("copy " + name + " from " + from.path() + " to");
  }
  // Whether the path exists. Each link on it is tested in turn: H5Lexists
  // on a path through a missing group fails. (A path through a dataset
  // still does, and throws; nothing asks for one.) A failure is a corrupt
  // group (its checksum) or a failed read, and throws.
  bool has(const std::string& name) const {
    auto exists = [&](const std::string& link) {
      const htri_t r = H5Lexists(id(), link.c_str(), H5P_DEFAULT);
      if (r < 0) part_path_.empty() ? read_failed("entry " + link) : write_failed("look up " + link + " in");
      return r > 0;
    };
    for (std::size_t slash = name.find('/', 1); slash != std::string::npos; slash = name.find('/', slash + 1))
      if (!exists(name.substr(0, slash))) return false;
    return exists(name);
  }

  // rows x cols array of X (cols = 1: a 1D dataset).
  template <class X>
  void write(const std::string& name, const X* data, std::size_t rows, std::size_t cols = 1) {
    const int rank = cols == 1 ? 1 : 2;
    const hsize_t dims[2] = {rows, cols};
    Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
    if (space.get() < 0) write_failed("create dataset " + name + " in");
    const Handle dcpl = layout(name, rank, dims, sizeof(X));
    Handle ds(H5Dcreate2(id(), name.c_str(), native_type<X>(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (ds.get() < 0) write_failed("create dataset " + name + " in");
    if (rows * cols > 0 && H5Dwrite(ds.get(), native_type<X>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      write_failed("write dataset " + name + " to");
    if (rows * cols * sizeof(X) > kCompactBytes) write_digest(ds.get(), name, fnv1a(data, rows * cols * sizeof(X)));
    // Data may wait in HDF5's buffers until the close: its write can fail here.
    if (ds.close() < 0) write_failed("write dataset " + name + " to");
  }
  template <class X>
  void write(const std::string& name, const std::vector<X>& v) {
    write(name, v.data(), v.size());
  }
  template <class X>
  void write_scalar(const std::string& name, X v) {
    write(name, &v, 1);
  }

  // Reads a dataset of exactly rows x cols elements.
  template <class X>
  void read(const std::string& name, X* data, std::size_t rows, std::size_t cols = 1) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    const Handle ds = open_dataset(name);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const hssize_t n = space.get() < 0 ? -1 : H5Sget_simple_extent_npoints(space.get());
    if (n < 0) read_failed("dataset " + name);
    if (n != hssize_t(rows * cols))
      throw InputError(path() + ": dataset " + name + " has " + std::to_string(n) + " elements, expected " + std::to_string(rows * cols));
    // (Fletcher32 chunks are verified here.)
    if (n > 0 && H5Dread(ds.get(), native_type<X>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) read_failed("dataset " + name);
    check_digest(ds.get(), native_type<X>(), name, data, std::size_t(n) * sizeof(X));
  }
  // Size of a dataset's first dimension.
  std::size_t rows(const std::string& name) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    const Handle ds = open_dataset(name);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    hsize_t dims[H5S_MAX_RANK] = {};
    const int rank = space.get() < 0 ? -1 : H5Sget_simple_extent_ndims(space.get());
    if (rank < 0 || rank > H5S_MAX_RANK || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0) read_failed("dataset " + name);
    return rank == 0 ? 1 : dims[0];
  }
  template <class X>
  X read_scalar(const std::string& name) const {
    X v{};
    read(name, &v, 1);
    return v;
  }

  // A fixed-length string (scalar dataset).
  void write_string(const std::string& name, const std::string& value) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    if (type.get() < 0 || H5Tset_size(type.get(), value.size() + 1) < 0) write_failed("create dataset " + name + " in");
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    if (space.get() < 0) write_failed("create dataset " + name + " in");
    // Short strings inside the object header (its 64 KiB limit); a longer
    // one (a report of many sections) contiguous with a digest of its bytes.
    const bool compact = value.size() + 1 <= kCompactStringBytes;
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (dcpl.get() < 0 || H5Pset_layout(dcpl.get(), compact ? H5D_COMPACT : H5D_CONTIGUOUS) < 0)
      write_failed("create dataset " + name + " in");
    Handle ds(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (ds.get() < 0) write_failed("create dataset " + name + " in");
    if (H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str()) < 0) write_failed("write dataset " + name + " to");
    if (!compact) write_digest(ds.get(), name, fnv1a(value.c_str(), value.size() + 1));
    if (ds.close() < 0) write_failed("write dataset " + name + " to");
  }
  std::string read_string(const std::string& name) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    const Handle ds = open_dataset(name);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (type.get() < 0) read_failed("dataset " + name);
    if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0)
      throw InputError(path() + ": dataset " + name + " is not a fixed-length string");
    std::string s(H5Tget_size(type.get()), '\0');
    if (H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()) < 0) read_failed("dataset " + name);
    check_digest(ds.get(), type.get(), name, s.data(), s.size());
    s.resize(std::strlen(s.c_str()));
    return s;
  }

 private:
  static std::string part_path_of(const std::string& path) { return path + ".part"; }

  // Not committed (an exception unwinds the writer, or commit failed):
  // close and remove the .part. Truncated first: on a full disk the close
  // writes HDF5's remaining metadata, which fits once the file's own blocks
  // are freed, so the close succeeds and the id is released (the file goes
  // anyway). The close's result is not checked: nothing is kept of it.
  void discard() noexcept {
    if (part_path_.empty() || committed_) return;
    if (file_.get() >= 0) {
      std::error_code ignored;
      std::filesystem::resize_file(part_path_, 0, ignored);
      file_.close();
    }
    std::remove(part_path_.c_str());
    part_path_.clear();
  }

  // Where a new dataset's bytes go so that all of them are checksummed.
  Handle layout(const std::string& name, int rank, const hsize_t* dims, std::size_t element_bytes) {
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (dcpl.get() < 0) write_failed("create dataset " + name + " in");
    const std::size_t row_bytes = element_bytes * (rank == 2 ? dims[1] : 1), bytes = row_bytes * dims[0];
    if (bytes <= kCompactBytes) {
      if (H5Pset_layout(dcpl.get(), H5D_COMPACT) < 0) write_failed("create dataset " + name + " in");
    } else {
      const hsize_t chunk[2] = {std::clamp<hsize_t>(kChunkBytes / row_bytes, 1, dims[0]), rank == 2 ? dims[1] : 1};
      if (H5Pset_chunk(dcpl.get(), rank, chunk) < 0 || H5Pset_fletcher32(dcpl.get()) < 0) write_failed("create dataset " + name + " in");
    }
    return dcpl;
  }

  // A chunked dataset's digest, an attribute in its (checksummed) header.
  void write_digest(hid_t ds, const std::string& name, std::uint64_t digest) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(space.get() < 0 ? -1 : H5Acreate2(ds, kDigest, H5T_NATIVE_UINT64, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (a.get() < 0 || H5Awrite(a.get(), H5T_NATIVE_UINT64, &digest) < 0) write_failed("write dataset " + name + " to");
  }
  // Read as another type, the bytes are HDF5's conversion: not checked.
  void check_digest(hid_t ds, hid_t memory_type, const std::string& name, const void* data, std::size_t bytes) const {
    const Handle type(H5Dget_type(ds), H5Tclose);
    if (H5Aexists(ds, kDigest) <= 0 || H5Tequal(type.get(), memory_type) <= 0) return;
    Handle a(H5Aopen(ds, kDigest, H5P_DEFAULT), H5Aclose);
    std::uint64_t stored = 0;
    if (a.get() < 0 || H5Aread(a.get(), H5T_NATIVE_UINT64, &stored) < 0) read_failed("dataset " + name);
    if (stored != fnv1a(data, bytes)) throw InputError(path() + ": dataset " + name + " fails its checksum: the file is corrupt");
  }
  static constexpr const char* kDigest = "fnv1a64";

  Handle open_dataset(const std::string& name) const {
    Handle ds(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds.get() < 0) read_failed("dataset " + name);
    return ds;
  }

  // "cannot <what> <file>.part: <reason>", e.g. "cannot write dataset
  // run/series/time_s to /x/run.h5.part: No space left on device".
  [[noreturn]] void write_failed(const std::string& what) const {
    throw IoError("cannot " + what + " " + part_path_of(final_path_) + ": " + detail::last_failure().reason);
  }
  // what: "dataset <name>" or "entry <name>".
  [[noreturn]] void read_failed(const std::string& what) const {
    const detail::Failure why = detail::last_failure();
    if (why.checksum) throw InputError(path() + ": " + what + " fails its checksum: the file is corrupt");
    if (why.system) throw IoError("cannot read " + what + " from " + path() + ": " + why.reason);
    throw InputError(path() + ": cannot read " + what + ": " + why.reason + " (a corrupt file, or not one of ours)");
  }

  Handle file_;
  std::string final_path_, part_path_;  // part_path_: set while a created file is not committed
  bool committed_ = false;
};

}  // namespace mixstress::h5
