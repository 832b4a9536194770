#pragma once
// Thin RAII layer over the HDF5 C API: datasets of arithmetic arrays (1D, or
// n x k for vectors), scalar and string attributes, and atomic creation
// (write to "<path>.part", rename on commit; a file that was not committed is
// removed, so no truncated file is ever left under the final name).
#include <hdf5.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "errors.hpp"

namespace mixstress::h5 {

template <class X> hid_t native_type() {
  if constexpr (std::is_same_v<X, double>) return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<X, float>) return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<X, std::int32_t>) return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<X, std::uint32_t>) return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<X, std::int64_t>) return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<X, std::uint64_t>) return H5T_NATIVE_UINT64;
  else static_assert(sizeof(X) == 0, "unsupported HDF5 element type");
}

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept { reset(); id_ = o.id_; close_ = o.close_; o.id_ = -1; return *this; }
  ~Handle() { reset(); }
  void reset() { if (id_ >= 0 && close_) close_(id_); id_ = -1; }
  hid_t get() const { return id_; }
 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

inline hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw RunError("HDF5: " + what);
  return id;
}

class File {
 public:
  // Creates "<path>.part" for writing; commit() renames it to path.
  static File create(const std::string& path) {
    File f;
    f.final_path_ = path;
    f.part_path_ = path + ".part";
    f.file_ = Handle(check(H5Fcreate(f.part_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "cannot create " + f.part_path_),
                     H5Fclose);
    return f;
  }
  static File open(const std::string& path) {
    if (!std::filesystem::exists(path)) throw InputError("file not found: " + path);
    File f;
    f.final_path_ = path;
    H5E_BEGIN_TRY { f.file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose); } H5E_END_TRY;
    if (f.file_.get() < 0) throw InputError("not an HDF5 file: " + path);
    return f;
  }
  File() = default;
  File(File&&) = default;
  File& operator=(File&&) = default;
  ~File() {
    // Not committed: remove the partial file.
    if (!part_path_.empty() && !committed_) {
      file_.reset();
      std::remove(part_path_.c_str());
    }
  }
  void commit() {
    H5Fflush(file_.get(), H5F_SCOPE_GLOBAL);
    file_.reset();
    std::filesystem::rename(part_path_, final_path_);
    committed_ = true;
  }
  hid_t id() const { return file_.get(); }
  const std::string& path() const { return final_path_; }

  void group(const std::string& name) {
    Handle g(check(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "cannot create group " + name), H5Gclose);
  }
  // Whether the path exists. Each link on it is tested in turn: H5Lexists
  // on a path through a missing group fails (and prints HDF5's error stack).
  // (A path through a dataset still does; nothing asks for one.)
  bool has(const std::string& name) const {
    for (std::size_t slash = name.find('/', 1); slash != std::string::npos; slash = name.find('/', slash + 1))
      if (H5Lexists(id(), name.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
    return H5Lexists(id(), name.c_str(), H5P_DEFAULT) > 0;
  }

  // rows x cols array of X (cols = 1: a 1D dataset).
  template <class X>
  void write(const std::string& name, const X* data, std::size_t rows, std::size_t cols = 1) {
    hsize_t dims[2] = {rows, cols};
    Handle space(check(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), "dataspace"), H5Sclose);
    Handle ds(check(H5Dcreate2(id(), name.c_str(), native_type<X>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                    "cannot create dataset " + name),
              H5Dclose);
    if (rows * cols > 0 && H5Dwrite(ds.get(), native_type<X>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw RunError("HDF5: cannot write " + name);
  }
  template <class X>
  void write(const std::string& name, const std::vector<X>& v) { write(name, v.data(), v.size()); }
  template <class X>
  void write_scalar(const std::string& name, X v) { write(name, &v, 1); }

  // Reads a dataset of exactly rows x cols elements.
  template <class X>
  void read(const std::string& name, X* data, std::size_t rows, std::size_t cols = 1) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    Handle ds(check(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "cannot open " + name), H5Dclose);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (n != hssize_t(rows * cols))
      throw InputError(path() + ": dataset " + name + " has " + std::to_string(n) + " elements, expected " + std::to_string(rows * cols));
    if (n > 0 && H5Dread(ds.get(), native_type<X>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw RunError("HDF5: cannot read " + name);
  }
  // Size of a dataset's first dimension.
  std::size_t rows(const std::string& name) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    Handle ds(check(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "cannot open " + name), H5Dclose);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    return dims[0];
  }
  template <class X>
  X read_scalar(const std::string& name) const {
    X v{};
    read(name, &v, 1);
    return v;
  }

  void write_string(const std::string& name, const std::string& value) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), value.size() + 1);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle ds(check(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                    "cannot create " + name),
              H5Dclose);
    H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.c_str());
  }
  std::string read_string(const std::string& name) const {
    if (!has(name)) throw InputError(path() + ": missing dataset " + name);
    Handle ds(check(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "cannot open " + name), H5Dclose);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    std::string s(H5Tget_size(type.get()), '\0');
    H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data());
    s.resize(std::strlen(s.c_str()));
    return s;
  }

 private:
  Handle file_;
  std::string final_path_, part_path_;
  bool committed_ = false;
};

}  // namespace mixstress::h5
