// pyThermoNDT HDF5 files (../shared/data/README.md §6b). Layout, C order:
//   /Data/Tdata                 uint16 rows x cols x frames, indices into the look-up table
//   /MetaData/LookUpTable       float64 kelvin per index (absent: values stay raw counts)
//   /MetaData/DomainValues      float64 frame times, s
//   /MetaData/ExcitationSignal  float64 per frame, > 0 while the source is on (optional)
//   /GroundTruth/DefectMask     uint8 rows x cols (optional)
//   /MetaData @SimulationParameter  JSON (in example-data2 a JSON string inside a JSON string)
#include <cmath>
#include <optional>

#include "hdf5_handle.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/thermo/thermogram_io.hpp"

namespace inspect3d::thermo {
namespace {

using nlohmann::json;

constexpr const char kData[] = "/Data/Tdata";
constexpr const char kLut[] = "/MetaData/LookUpTable";
constexpr const char kTimes[] = "/MetaData/DomainValues";
constexpr const char kExcitation[] = "/MetaData/ExcitationSignal";
constexpr const char kMask[] = "/GroundTruth/DefectMask";

std::vector<double> read_vector(const h5::File& f, const std::string& name, size_t expected) {
  std::vector<double> v(expected);
  f.read(name, H5T_NATIVE_DOUBLE, v.data(), expected);
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw input_error(f.path(), name + "[" + std::to_string(i) + "]", "not finite");
  return v;
}

/// Tdata (pixel-major in the file) -> frame-major values, through the LUT when there is one.
void read_frames(const h5::File& f, Thermogram& t) {
  const size_t frames = t.times_s.size(), pixels = t.frame_pixels();
  std::vector<std::uint16_t> raw(pixels * frames);
  f.read(kData, H5T_NATIVE_UINT16, raw.data(), raw.size());
  std::vector<double> lut;
  if (f.has(kLut)) {
    const std::vector<hsize_t> d = f.dims(kLut);
    lut = read_vector(f, kLut, d.size() == 1 ? static_cast<size_t>(d[0]) : 0);
  }
  t.unit = lut.empty() ? "counts" : "K";
  t.values.resize(raw.size());
  for (size_t p = 0; p < pixels; ++p)
    for (size_t k = 0; k < frames; ++k) {
      const std::uint16_t v = raw[p * frames + k];
      if (!lut.empty() && v >= lut.size())
        throw input_error(f.path(), kData,
                          "value " + std::to_string(v) + " is past the end of the " +
                              std::to_string(lut.size()) + "-entry LookUpTable");
      t.values[k * pixels + p] = lut.empty() ? v : static_cast<float>(lut[v]);
    }
}

/// The source is on where the signal is > 0: one short run is a flash, a run longer than 5 % of
/// the record a step. Its duration is the run's length in frames times the frame period, unless
/// the simulation table gives the pulse length (t_p: 20 ms in example-data2, one 32 ms frame).
Excitation read_excitation(const h5::File& f, const std::vector<double>& times) {
  if (!f.has(kExcitation)) return {};
  const std::vector<double> s = read_vector(f, kExcitation, times.size());
  size_t first = 0;
  while (first < s.size() && !(s[first] > 0.0)) ++first;
  if (first == s.size()) return {};
  size_t end = first;
  while (end < s.size() && s[end] > 0.0) ++end;
  const double period = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  const bool step = static_cast<double>(end - first) > 0.05 * static_cast<double>(s.size());
  return {step ? ExcitationKind::Step : ExcitationKind::Flash, times[first],
          static_cast<double>(end - first) * period};
}

ImageU8 read_mask(const h5::File& f, int width, int height) {
  if (!f.has(kMask)) return {};
  const std::vector<hsize_t> d = f.dims(kMask);
  if (d.size() != 2 || d[0] != static_cast<hsize_t>(height) || d[1] != static_cast<hsize_t>(width))
    throw input_error(
        f.path(), kMask,
        "expected rows x cols = " + std::to_string(height) + " x " + std::to_string(width));
  ImageU8 mask(width, height);
  f.read(kMask, H5T_NATIVE_UINT8, mask.pixels.data(), mask.pixels.size());
  return mask;
}

/// JSON, or a JSON string holding JSON (decoded until it is not a string any more).
json decode_parameters(const h5::File& f) {
  std::string text = f.string_attribute("/MetaData", "SimulationParameter");
  if (text.empty()) return nullptr;
  json j;
  for (int depth = 0; depth < 3; ++depth) {
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      throw input_error(f.path(), "/MetaData@SimulationParameter",
                        std::string("malformed JSON: ") + e.what());
    }
    if (!j.is_string()) return j;
    text = j.get<std::string>();
  }
  return j;
}

/// The Value of row `name` of the Name / Expression / Description / Value / Unit table (first row
/// the header), when the table has that form and the value is a finite number.
std::optional<double> table_value(const json& table, const std::string& name) {
  if (!table.is_array()) return std::nullopt;
  for (const json& row : table)
    if (row.is_array() && row.size() >= 4 && row[0] == name && row[3].is_number() &&
        std::isfinite(row[3].get<double>()))
      return row[3].get<double>();
  return std::nullopt;
}

/// Pixel size (ds_lat, m) and pulse length (t_p, s) from the simulation table when present.
void apply_parameters(const json& table, Thermogram& t) {
  if (const auto ds = table_value(table, "ds_lat"); ds && *ds > 0.0) t.pixel_mm = *ds * 1000.0;
  if (const auto tp = table_value(table, "t_p");
      tp && *tp > 0.0 && t.excitation.kind == ExcitationKind::Flash)
    t.excitation.duration_s = *tp;
}

}  // namespace

PyThermoNdtFile read_pythermondt(const std::filesystem::path& path) {
  const h5::SilenceErrors quiet;
  const h5::File f(path.string());
  const std::vector<hsize_t> d = f.dims(kData);
  if (d.size() != 3)
    throw input_error(f.path(), kData,
                      "rank " + std::to_string(d.size()) + ", expected rows x cols x frames");
  check_cube_size(static_cast<long long>(d[1]), static_cast<long long>(d[0]),
                  static_cast<long long>(d[2]), f.path(), kData);
  PyThermoNdtFile out;
  Thermogram& t = out.thermogram;
  t.source = f.path();
  t.height = static_cast<int>(d[0]);
  t.width = static_cast<int>(d[1]);
  t.times_s = read_vector(f, kTimes, static_cast<size_t>(d[2]));
  read_frames(f, t);
  t.excitation = read_excitation(f, t.times_s);
  out.defect_mask = read_mask(f, t.width, t.height);
  out.simulation_parameters = decode_parameters(f);
  apply_parameters(out.simulation_parameters, t);
  validate(t, f.path());
  return out;
}

}  // namespace inspect3d::thermo
