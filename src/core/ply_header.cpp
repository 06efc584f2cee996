// PLY header parsing and count validation.
#include <charconv>

#include "core/ply_detail.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::ply_detail {

using io_detail::line_field;
using io_detail::LineCursor;
using io_detail::next_token;

bool PlyElement::has_lists() const {
  for (const auto& p : properties)
    if (p.is_list) return true;
  return false;
}

size_t PlyElement::min_binary_record_size() const {
  size_t s = 0;
  for (const auto& p : properties) s += io_detail::scalar_size(p.is_list ? p.count_type : p.type);
  return s;
}

int PlyElement::find(const std::string& n) const {
  for (size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == n) return static_cast<int>(i);
  return -1;
}

const PlyElement* PlyHeader::element(const std::string& n) const {
  for (const auto& e : elements)
    if (e.name == n) return &e;
  return nullptr;
}

namespace {

/// At most 40 characters of a token, with bytes that are not printable ASCII shown as '?'
/// (binary data read as header text when 'end_header' is missing).
std::string printable(std::string_view tok) {
  std::string out(tok.substr(0, 40));
  for (char& c : out)
    if (c < 32 || c > 126) c = '?';
  return out;
}

struct HeaderParser {
  const std::string& file;
  LineCursor cursor;
  PlyHeader header;

  [[noreturn]] void fail(const std::string& what) const {
    throw input_error(file, line_field(cursor.line_number()), what);
  }

  ScalarType type(std::string_view name) const {
    const auto t = io_detail::ply_type_from_name(name);
    if (!t) fail("unknown property type '" + std::string(name) + "'");
    return *t;
  }

  template <typename T>
  T integer(std::string_view tok, const char* what) const {
    T v{};
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (tok.empty() || ec != std::errc() || ptr != tok.data() + tok.size())
      fail(std::string("bad ") + what + " '" + std::string(tok) + "'");
    return v;
  }

  void format(std::string_view rest) {
    const std::string_view enc = next_token(rest);
    if (enc == "ascii")
      header.encoding = PlyEncoding::Ascii;
    else if (enc == "binary_little_endian")
      header.encoding = PlyEncoding::BinaryLittleEndian;
    else if (enc == "binary_big_endian")
      header.encoding = PlyEncoding::BinaryBigEndian;
    else
      fail("unknown format '" + std::string(enc) + "'");
  }

  void element(std::string_view rest) {
    PlyElement e;
    e.name = std::string(next_token(rest));
    if (e.name.empty()) fail("element without a name");
    e.count = integer<size_t>(next_token(rest), "element count");
    e.header_line = cursor.line_number();
    header.elements.push_back(std::move(e));
  }

  void property(std::string_view rest) {
    if (header.elements.empty()) fail("property before any element");
    PlyProperty p;
    std::string_view tok = next_token(rest);
    if (tok == "list") {
      p.is_list = true;
      p.count_type = type(next_token(rest));
      if (!io_detail::is_integer(p.count_type)) fail("list count type must be an integer type");
      tok = next_token(rest);
    }
    p.type = type(tok);
    p.name = std::string(next_token(rest));
    if (p.name.empty()) fail("property without a name");
    header.elements.back().properties.push_back(std::move(p));
  }

  void obj_info(std::string_view rest) {
    if (next_token(rest) != "inspect3d_grid") return;  // free text otherwise
    const int w = integer<int>(next_token(rest), "inspect3d_grid width");
    const int h = integer<int>(next_token(rest), "inspect3d_grid height");
    if (w <= 0 || h <= 0) fail("inspect3d_grid size must be positive");
    header.grid = std::make_pair(w, h);
    header.grid_line = cursor.line_number();
  }

  /// Returns true at end_header.
  bool line(std::string_view text) {
    std::string_view rest = text;
    const std::string_view key = next_token(rest);
    if (key == "format")
      format(rest);
    else if (key == "element")
      element(rest);
    else if (key == "property")
      property(rest);
    else if (key == "obj_info")
      obj_info(rest);
    else if (key == "end_header")
      return true;
    else if (key != "comment" && !key.empty())
      fail("unknown header keyword '" + printable(key) + "' (or missing 'end_header')");
    return false;
  }
};

/// An element without properties takes no bytes, so no file size bounds its count (a 56-byte file
/// could declare 4e9 of them), and its records hold nothing: it is rejected.
void check_has_properties(const PlyElement& e, const std::string& file) {
  if (e.properties.empty())
    throw input_error(file, line_field(e.header_line),
                      "element '" + e.name + "' (count " + std::to_string(e.count) +
                          ") has no properties: nothing to read (corrupt header?)");
}

/// Every element needs at least a minimum number of bytes per record, so a count the file cannot
/// hold is rejected before any allocation sized by it.
void check_counts(const PlyHeader& h, size_t available, const std::string& file) {
  size_t need = 0;
  for (const auto& e : h.elements) {
    check_has_properties(e, file);
    const size_t per_record =
        h.encoding == PlyEncoding::Ascii
            ? e.properties.size()  // >= 1 digit + 1 separator per value, halved
            : e.min_binary_record_size();
    const size_t left = available > need ? available - need : 0;
    if (e.count > left / per_record)
      throw input_error(file, line_field(e.header_line),
                        "element '" + e.name + "' count " + std::to_string(e.count) +
                            " does not fit in the " + std::to_string(available) +
                            " data bytes of the file (truncated or bad count)");
    need += e.count * per_record;  // <= available: cannot overflow
  }
}

}  // namespace

PlyHeader parse_header(std::string_view bytes, const std::string& file) {
  HeaderParser p{file, LineCursor(bytes.data(), bytes.size()), {}};
  std::string_view text;
  std::string_view magic;
  if (!p.cursor.next(magic) || next_token(magic) != "ply" || !next_token(magic).empty())
    p.fail("not a PLY file (first line is not 'ply')");
  if (!p.cursor.next(text) || next_token(text) != "format") p.fail("missing 'format' line");
  p.format(text);
  bool ended = false;
  while (!ended && p.cursor.next(text)) ended = p.line(text);
  if (!ended) throw input_error(file, "header", "missing 'end_header'");
  p.header.data_offset = p.cursor.position();
  p.header.data_first_line = p.cursor.line_number() + 1;
  check_counts(p.header, bytes.size() - p.header.data_offset, file);
  return p.header;
}

}  // namespace inspect3d::ply_detail
