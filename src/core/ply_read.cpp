// PLY reader: maps vertex properties to cloud attributes and decodes the data section.
#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "core/ply_detail.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/ply.hpp"

namespace inspect3d {

namespace {

using io_detail::load;
using io_detail::ScalarType;
using ply_detail::PlyElement;
using ply_detail::PlyHeader;

/// Where the values of one scalar property go.
struct Target {
  enum class Kind { Skip, Float, Color, Flag };
  Kind kind = Kind::Skip;
  float* f = nullptr;
  std::uint8_t* u = nullptr;
  size_t stride = 1;
  bool unit_range = false;  ///< colour stored as float in [0, 1] (Open3D) rather than 0..255
};

/// Integer colours are clamped to 0..255; float colours are in [0, 1] and scaled (NaN -> 0).
template <typename T>
std::uint8_t color_byte(T v, bool unit_range) {
  if constexpr (std::is_integral_v<T>) {
    return static_cast<std::uint8_t>(std::clamp<T>(
        v, 0, std::numeric_limits<T>::max() < 255 ? std::numeric_limits<T>::max() : T(255)));
  } else {
    const double scaled = unit_range ? static_cast<double>(v) * 255.0 : static_cast<double>(v);
    if (!(scaled > 0.0)) return 0;
    return static_cast<std::uint8_t>(std::min(scaled, 255.0) + 0.5);
  }
}

void put(const Target& t, size_t i, double v) {
  switch (t.kind) {
    case Target::Kind::Skip:
      return;
    case Target::Kind::Float:
      t.f[i * t.stride] = static_cast<float>(v);
      return;
    case Target::Kind::Color:
      t.u[i * t.stride] = color_byte(v, t.unit_range);
      return;
    case Target::Kind::Flag:
      t.u[i] = v != 0.0 ? 1 : 0;
      return;
  }
}

/// One property of n fixed-size records (stride bytes apart) into its target: the type, byte
/// order and target kind are fixed per call, so each loop is a plain strided copy.
/// Records first..first+n-1 are decoded; src points at the property in record `first`.
template <typename T, bool kSwap>
void decode_column(const char* src, size_t stride, size_t first, size_t n, const Target& t) {
  switch (t.kind) {
    case Target::Kind::Skip:
      return;
    case Target::Kind::Float: {
      float* dst = t.f + first * t.stride;
      for (size_t i = 0; i < n; ++i)
        dst[i * t.stride] = static_cast<float>(load<T>(src + i * stride, kSwap));
      return;
    }
    case Target::Kind::Color: {
      std::uint8_t* dst = t.u + first * t.stride;
      for (size_t i = 0; i < n; ++i)
        dst[i * t.stride] = color_byte(load<T>(src + i * stride, kSwap), t.unit_range);
      return;
    }
    case Target::Kind::Flag:
      for (size_t i = 0; i < n; ++i)
        t.u[first + i] = load<T>(src + i * stride, kSwap) != T(0) ? 1 : 0;
      return;
  }
}

/// One element's destinations: a target per property, and for faces the index list.
struct ElementPlan {
  std::vector<Target> targets;
  int face_list = -1;
  size_t vertex_count = 0;
  std::vector<Eigen::Vector3i>* triangles = nullptr;
};

/// The first property group whose three names are all present as scalars, or nullopt.
std::optional<std::array<int, 3>> find_group(const PlyElement& e,
                                             std::initializer_list<std::array<const char*, 3>> gs) {
  for (const auto& g : gs) {
    std::array<int, 3> idx{};
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      idx[k] = e.find(g[k]);
      ok = ok && idx[k] >= 0 && !e.properties[idx[k]].is_list;
    }
    if (ok) return idx;
  }
  return std::nullopt;
}

/// Address of component k of the first point, or nullptr for an empty cloud (`element vertex 0`
/// is valid and has no first point to refer to).
template <typename Vec>
auto* component(std::vector<Vec>& v, int k) {
  return v.empty() ? nullptr : v.front().data() + k;
}

ElementPlan plan_vertices(const PlyElement& e, PointCloud& cloud, const std::string& file) {
  const size_t n = e.count;
  if (n > static_cast<size_t>(INT_MAX))
    throw input_error(file, "element 'vertex'", "too many vertices: " + std::to_string(n));
  const auto xyz = find_group(e, {{"x", "y", "z"}});
  if (!xyz)
    throw input_error(file, io_detail::line_field(e.header_line),
                      "vertex element lacks scalar properties x, y and z");
  const auto nrm = find_group(e, {{"nx", "ny", "nz"}});
  const auto rgb = find_group(e, {{"red", "green", "blue"},
                                  {"r", "g", "b"},
                                  {"diffuse_red", "diffuse_green", "diffuse_blue"}});
  const int valid = e.find("valid");
  cloud.positions.resize(n);
  if (nrm) cloud.normals.resize(n);
  if (rgb) cloud.colors.resize(n);
  if (valid >= 0 && !e.properties[valid].is_list) cloud.valid.resize(n);

  ElementPlan plan;
  plan.targets.resize(e.properties.size());
  std::vector<bool> claimed(e.properties.size(), false);
  for (int k = 0; k < 3; ++k) {
    plan.targets[(*xyz)[k]] = {Target::Kind::Float, component(cloud.positions, k), nullptr, 3};
    if (nrm)
      plan.targets[(*nrm)[k]] = {Target::Kind::Float, component(cloud.normals, k), nullptr, 3};
    if (rgb) {
      const bool unit = !io_detail::is_integer(e.properties[(*rgb)[k]].type);
      plan.targets[(*rgb)[k]] = {Target::Kind::Color, nullptr, component(cloud.colors, k), 3, unit};
    }
  }
  if (!cloud.valid.empty())
    plan.targets[valid] = {Target::Kind::Flag, nullptr, cloud.valid.data(), 1};
  // Every other scalar property becomes a named float field. Fields are created first, then
  // pointed at, because adding fields moves the ScalarField objects.
  std::vector<size_t> scalar_props;
  for (size_t p = 0; p < e.properties.size(); ++p)
    if (plan.targets[p].kind == Target::Kind::Skip && !e.properties[p].is_list) {
      cloud.add_scalar(e.properties[p].name);
      scalar_props.push_back(p);
    }
  for (size_t p : scalar_props)
    plan.targets[p] = {Target::Kind::Float, cloud.scalar(e.properties[p].name)->values.data(),
                       nullptr, 1};
  if (n == 0)
    for (auto& t : plan.targets) t.kind = Target::Kind::Skip;  // no storage to point at
  return plan;
}

ElementPlan plan_faces(const PlyElement& e, size_t vertex_count,
                       std::vector<Eigen::Vector3i>& triangles) {
  ElementPlan plan;
  plan.targets.resize(e.properties.size());
  plan.face_list = e.find("vertex_indices");
  if (plan.face_list < 0) plan.face_list = e.find("vertex_index");
  if (plan.face_list >= 0 && !e.properties[plan.face_list].is_list) plan.face_list = -1;
  plan.vertex_count = vertex_count;
  plan.triangles = &triangles;
  triangles.reserve(e.count);
  return plan;
}

class DataReader {
 public:
  DataReader(const std::string& file, std::string_view bytes, const PlyHeader& h)
      : file_(file),
        bytes_(bytes),
        swap_(io_detail::needs_swap(h.encoding == PlyEncoding::BinaryLittleEndian)),
        pos_(h.data_offset),
        lines_(bytes.data(), bytes.size(), h.data_offset, h.data_first_line - 1) {}

  void binary(const PlyElement& e, const ElementPlan& plan) {
    if (!e.has_lists()) return binary_columns(e, plan);
    for (size_t r = 0; r < e.count; ++r)
      for (size_t k = 0; k < e.properties.size(); ++k) binary_property(e, plan, r, k);
  }

  void ascii(const PlyElement& e, const ElementPlan& plan);

 private:
  void need(size_t n, const PlyElement& e, size_t r) const {
    if (n > bytes_.size() - pos_)
      throw input_error(file_, "element '" + e.name + "' record " + std::to_string(r),
                        "truncated binary data (needs " + std::to_string(n) + " more bytes, " +
                            std::to_string(bytes_.size() - pos_) + " left)");
  }

  /// Fixed-size records: one tight loop per property, over blocks of records small enough to
  /// stay in cache while every property of the block is decoded.
  void binary_columns(const PlyElement& e, const ElementPlan& plan) {
    const size_t stride = e.min_binary_record_size();
    if (e.count > 0) need(stride * e.count, e, 0);
    std::vector<size_t> offsets;
    for (size_t k = 0, off = 0; k < e.properties.size(); ++k) {
      offsets.push_back(off);
      off += io_detail::scalar_size(e.properties[k].type);
    }
    const size_t block = std::max<size_t>(1, (size_t{64} << 10) / stride);
    for (size_t first = 0; first < e.count; first += block) {
      const size_t n = std::min(block, e.count - first);
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Target& t = plan.targets[k];
        if (t.kind == Target::Kind::Skip) continue;
        const char* src = bytes_.data() + pos_ + first * stride + offsets[k];
        io_detail::with_type(e.properties[k].type, [&](auto tag) {
          using T = decltype(tag);
          if (swap_)
            decode_column<T, true>(src, stride, first, n, t);
          else
            decode_column<T, false>(src, stride, first, n, t);
        });
      }
    }
    pos_ += stride * e.count;
  }

  void binary_property(const PlyElement& e, const ElementPlan& plan, size_t r, size_t k) {
    const auto& p = e.properties[k];
    if (!p.is_list) {
      const size_t s = io_detail::scalar_size(p.type);
      need(s, e, r);
      put(plan.targets[k], r, io_detail::load_as_double(bytes_.data() + pos_, p.type, swap_));
      pos_ += s;
      return;
    }
    const size_t cs = io_detail::scalar_size(p.count_type);
    need(cs, e, r);
    const double count = io_detail::load_as_double(bytes_.data() + pos_, p.count_type, swap_);
    pos_ += cs;
    if (count < 0)
      throw input_error(file_, "element '" + e.name + "' record " + std::to_string(r),
                        "negative list length " + std::to_string(count) + " for " + p.name);
    const size_t is = io_detail::scalar_size(p.type);
    // Compared as double first so that a bogus 64-bit count cannot overflow the byte count.
    if (count * static_cast<double>(is) > static_cast<double>(bytes_.size() - pos_))
      throw input_error(file_, "element '" + e.name + "' record " + std::to_string(r),
                        "list length " + std::to_string(count) + " of " + p.name +
                            " runs past the end of the file (truncated or bad count)");
    const size_t items = static_cast<size_t>(count);
    need(items * is, e, r);
    if (static_cast<int>(k) == plan.face_list) {
      polygon_.resize(items);
      for (size_t i = 0; i < items; ++i)
        polygon_[i] = io_detail::load_as_double(bytes_.data() + pos_ + i * is, p.type, swap_);
      emit_polygon(plan, "element 'face' record " + std::to_string(r));
    }
    pos_ += items * is;
  }

  /// Fan triangulation (v0, vi, vi+1); polygons with fewer than 3 corners add nothing.
  void emit_polygon(const ElementPlan& plan, const std::string& where) const {
    for (double v : polygon_)
      if (!(v >= 0 && v < static_cast<double>(plan.vertex_count)) || v != std::floor(v))
        throw input_error(file_, where,
                          "face index " + std::to_string(v) + " outside the " +
                              std::to_string(plan.vertex_count) + " vertices");
    for (size_t i = 1; i + 1 < polygon_.size(); ++i)
      plan.triangles->emplace_back(static_cast<int>(polygon_[0]), static_cast<int>(polygon_[i]),
                                   static_cast<int>(polygon_[i + 1]));
  }

  const std::string& file_;
  std::string_view bytes_;
  bool swap_;
  size_t pos_;
  io_detail::LineCursor lines_;
  std::vector<double> polygon_;
};

void DataReader::ascii(const PlyElement& e, const ElementPlan& plan) {
  std::string_view line;
  for (size_t r = 0; r < e.count; ++r) {
    if (!lines_.next_nonblank(line))
      throw input_error(file_, "element '" + e.name + "'",
                        "data ends after " + std::to_string(r) + " of " + std::to_string(e.count) +
                            " records (truncated)");
    const std::string where = io_detail::line_field(lines_.line_number());
    auto number = [&](const std::string& prop) {
      const std::string_view tok = io_detail::next_token(line);
      double v = 0;
      if (tok.empty()) throw input_error(file_, where, "missing value for property " + prop);
      if (!io_detail::parse_number(tok, v))
        throw input_error(file_, where,
                          "non-numeric value '" + std::string(tok.substr(0, 40)) + "' for " + prop);
      return v;
    };
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const auto& p = e.properties[k];
      const double v = number(p.name);
      if (!p.is_list) {
        put(plan.targets[k], r, v);
        continue;
      }
      // Each list item needs at least two characters of the rest of the line.
      if (!(v >= 0 && v <= static_cast<double>(line.size())) || v != std::floor(v))
        throw input_error(file_, where, "bad list length " + std::to_string(v) + " for " + p.name);
      polygon_.resize(static_cast<size_t>(v));
      for (double& item : polygon_) item = number(p.name);
      if (static_cast<int>(k) == plan.face_list) emit_polygon(plan, where);
    }
    if (!io_detail::next_token(line).empty())
      throw input_error(file_, where,
                        "more values than the " + std::to_string(e.properties.size()) +
                            " properties of element '" + e.name + "'");
  }
}

void apply_grid(const PlyHeader& h, PointCloud& cloud, const std::string& file) {
  const size_t n = cloud.positions.size();
  cloud.width = static_cast<int>(n);
  cloud.height = 1;
  if (!h.grid) return;
  const auto [w, hh] = *h.grid;
  if (static_cast<size_t>(w) * static_cast<size_t>(hh) != n)
    throw input_error(file, io_detail::line_field(h.grid_line),
                      "inspect3d_grid " + std::to_string(w) + " x " + std::to_string(hh) +
                          " does not match the " + std::to_string(n) + " vertices");
  cloud.width = w;
  cloud.height = hh;
}

/// A vertex with a non-finite coordinate is an invalid point (how organized clouds mark their
/// holes, ply.hpp). Organized clouds always get a validity array; unorganized ones only when a
/// point is invalid. A `valid` property (older inspect3d files) has been read already.
void mark_nonfinite_invalid(PointCloud& cloud) {
  bool any_nonfinite = false;
  for (const auto& p : cloud.positions) any_nonfinite = any_nonfinite || !p.allFinite();
  if (!any_nonfinite && !cloud.organized()) return;
  if (cloud.valid.empty()) cloud.valid.assign(cloud.size(), 1);
  if (!any_nonfinite) return;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.positions[i].allFinite()) cloud.valid[i] = 0;
}

PlyContents read_ply_unguarded(const std::filesystem::path& path, const std::string& file) {
  const io_detail::MappedFile mapped(path);
  const std::string_view bytes = mapped.bytes();
  const PlyHeader header = ply_detail::parse_header(bytes, file);
  const PlyElement* vertex = header.element("vertex");
  PlyContents out;
  DataReader reader(file, bytes, header);
  for (const auto& e : header.elements) {
    ElementPlan plan;
    if (&e == vertex)
      plan = plan_vertices(e, out.cloud, file);
    else if (e.name == "face")
      plan = plan_faces(e, vertex ? vertex->count : 0, out.triangles);
    else
      plan.targets.resize(e.properties.size());  // skipped element
    if (header.encoding == PlyEncoding::Ascii)
      reader.ascii(e, plan);
    else
      reader.binary(e, plan);
  }
  apply_grid(header, out.cloud, file);
  mark_nonfinite_invalid(out.cloud);
  return out;
}

}  // namespace

PlyContents read_ply(const std::filesystem::path& path) {
  const std::string file = path.string();
  return io_detail::reader_boundary(file, [&] { return read_ply_unguarded(path, file); });
}

}  // namespace inspect3d
