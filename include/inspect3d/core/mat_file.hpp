#pragma once
// Reader for MATLAB level-5 MAT-files (the "MATLAB 5.0 MAT-file" format that save -v6/-v7
// writes; MathWorks, "MAT-File Format", R2023a, ch. 1): a 128-byte header, then data elements
// (8-byte tag: type + byte count, or the 4-byte "small element" form), each top-level element a
// miMATRIX or a miCOMPRESSED (zlib) wrapper around one.
//
//   const MatFile mat = read_mat_file(path, {"xyz", "c"});
//   const MatArray& xyz = mat.at("xyz");   // xyz.dims = {1352, 1688, 3}, column-major doubles
//
// Supported: little-endian files, real (non-complex) full numeric arrays of class double or
// uint8 (logical included), stored with any numeric storage type (MATLAB stores a double array
// of small integers as miUINT8, for example). Anything else that is requested (char, cell,
// struct, sparse, complex, big-endian, level 7.3/HDF5) and every truncation or inconsistency
// throws InputError naming the file, the variable and the offending field.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace inspect3d {

enum class MatClass { Double, UInt8 };

/// One variable. Elements are in MATLAB's column-major order: element (i0, i1, i2, ...) is at
/// i0 + dims[0] * (i1 + dims[1] * (i2 + ...)).
struct MatArray {
  std::string name;
  MatClass type = MatClass::Double;
  bool logical = false;
  std::vector<size_t> dims;          ///< at least 2 (MATLAB arrays are never 1-D)
  std::vector<double> doubles;       ///< the values when type == Double
  std::vector<std::uint8_t> uint8s;  ///< the values when type == UInt8

  [[nodiscard]] size_t numel() const;
  /// Column-major index of (row, col, page).
  [[nodiscard]] size_t index(size_t row, size_t col, size_t page = 0) const {
    return row + dims[0] * (col + dims[1] * page);
  }
};

struct MatFile {
  std::string path;
  std::string header_text;  ///< the 116-byte descriptive text, trailing blanks removed
  std::vector<MatArray> arrays;

  [[nodiscard]] const MatArray* find(const std::string& name) const;
  /// InputError naming the file when there is no variable `name` (or it was not requested).
  [[nodiscard]] const MatArray& at(const std::string& name) const;
};

/// Reads the variables named in `names` (all variables when empty; a variable not named is
/// skipped without decompressing it). A named variable that is missing is not an error here:
/// MatFile::at() reports it.
[[nodiscard]] MatFile read_mat_file(const std::filesystem::path& path,
                                    const std::vector<std::string>& names = {});

}  // namespace inspect3d
