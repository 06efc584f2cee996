#include "hdf5_handle.hpp"

#include <filesystem>

#include "inspect3d/core/error.hpp"

namespace inspect3d::thermo::h5 {
namespace {

hid_t open_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw input_error(path, "", "no such file (or not a regular file)");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw input_error(path, "", "not an HDF5 file");
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw input_error(path, "", "cannot be opened by libhdf5 (corrupt?)");
  return id;
}

}  // namespace

File::File(const std::string& path) : path_(path), file_(open_file(path), H5Fclose) {}

bool File::has(const std::string& object) const {
  // H5Lexists fails (rather than returning 0) when an intermediate group is missing, so walk the
  // path one component at a time.
  size_t pos = 0;
  while ((pos = object.find('/', pos + 1)) != std::string::npos)
    if (H5Lexists(file_.get(), object.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  return H5Lexists(file_.get(), object.c_str(), H5P_DEFAULT) > 0;
}

std::vector<hsize_t> File::dims(const std::string& name) const {
  if (!has(name)) throw input_error(path_, name, "dataset missing");
  const Handle ds(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) throw input_error(path_, name, "not a dataset");
  const Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0 || rank > 8) throw input_error(path_, name, "unreadable dataspace");
  std::vector<hsize_t> d(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return d;
}

void File::read(const std::string& name, hid_t mem_type, void* out, size_t count) const {
  size_t n = 1;
  for (hsize_t d : dims(name)) n *= static_cast<size_t>(d);
  if (n != count)
    throw input_error(path_, name,
                      std::to_string(n) + " elements, expected " + std::to_string(count));
  const Handle ds(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  const Handle type(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    throw input_error(path_, name, "not a numeric dataset");
  if (H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    throw input_error(path_, name, "read failed (corrupt or truncated data)");
}

std::string File::string_attribute(const std::string& object, const std::string& attr) const {
  if (!has(object)) return {};
  const Handle obj(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid() || H5Aexists(obj.get(), attr.c_str()) <= 0) return {};
  const Handle a(H5Aopen(obj.get(), attr.c_str(), H5P_DEFAULT), H5Aclose);
  const Handle type(H5Aget_type(a.get()), H5Tclose);
  const Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw input_error(path_, object + "@" + attr, "not a single string");
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw input_error(path_, object + "@" + attr, "not a string attribute");
  if (H5Tis_variable_str(type.get()) > 0) {
    const Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // UTF-8 does not convert to ASCII
    char* text = nullptr;
    if (H5Aread(a.get(), mem.get(), &text) < 0 || text == nullptr)
      throw input_error(path_, object + "@" + attr, "read failed");
    std::string s(text);
    H5free_memory(text);
    return s;
  }
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > (size_t{64} << 20))
    throw input_error(path_, object + "@" + attr, "string of " + std::to_string(size) + " bytes");
  std::string s(size, '\0');
  if (H5Aread(a.get(), type.get(), s.data()) < 0)
    throw input_error(path_, object + "@" + attr, "read failed");
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

}  // namespace inspect3d::thermo::h5
