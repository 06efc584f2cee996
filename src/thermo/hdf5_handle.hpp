#pragma once
// Small RAII helpers over the libhdf5 C API for the pyThermoNDT reader.
#include <hdf5.h>

#include <string>
#include <vector>

namespace inspect3d::thermo::h5 {

/// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

/// libhdf5 prints an error stack on stderr for every failed call by default; library code must
/// not print, so the automatic printing is switched off while a file is read and restored after.
/// (This handler is process-wide in libhdf5; the reader is not meant to run beside other HDF5
/// users in other threads.)
class SilenceErrors {
 public:
  SilenceErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  SilenceErrors(const SilenceErrors&) = delete;
  SilenceErrors& operator=(const SilenceErrors&) = delete;
  ~SilenceErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// An open file; dataset and attribute access that throws InputError naming the file and the
/// object (hdf5_handle.cpp).
class File {
 public:
  explicit File(const std::string& path);
  [[nodiscard]] bool has(const std::string& object) const;
  /// The dimensions of dataset `name` (InputError when it is missing or not a simple dataspace).
  [[nodiscard]] std::vector<hsize_t> dims(const std::string& name) const;
  /// All of dataset `name`, converted by libhdf5 to the memory type (H5T_NATIVE_*); `count` is the
  /// expected number of elements (checked against the dataspace before reading).
  void read(const std::string& name, hid_t mem_type, void* out, size_t count) const;
  /// A string attribute of an object (fixed or variable length); empty when it does not exist.
  [[nodiscard]] std::string string_attribute(const std::string& object,
                                             const std::string& attr) const;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  Handle file_;
};

}  // namespace inspect3d::thermo::h5
