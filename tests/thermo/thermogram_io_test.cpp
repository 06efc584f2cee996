// Thermogram validation, the directory format (round trips) and the two real-set readers.
#include "inspect3d/thermo/thermogram_io.hpp"

#include <gtest/gtest.h>
#include <hdf5/serial/hdf5.h>  // to write malformed pyThermoNDT files (Debian libhdf5-dev)

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"

namespace fs = std::filesystem;
using namespace inspect3d;
using namespace inspect3d::thermo;

namespace {

Thermogram ramp(int w, int h, int n, double dt) {
  Thermogram t;
  t.width = w;
  t.height = h;
  for (int k = 0; k < n; ++k) t.times_s.push_back(k * dt);
  t.values.resize(t.frame_pixels() * n);
  for (size_t i = 0; i < t.values.size(); ++i) t.values[i] = 293.0f + 0.01f * (i % 977);
  t.excitation = {ExcitationKind::Flash, 0.0, 0.002};
  return t;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("inspect3d_thermo_" + name);
  fs::remove_all(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

/// An HDF5 file with /Data/Tdata (uint16, `dims`) and, when `with_times`, /MetaData/DomainValues
/// of `frames` evenly spaced times.
void write_h5(const fs::path& path, const std::vector<hsize_t>& dims, bool with_times,
              hsize_t frames) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t data = H5Gcreate2(file, "/Data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t meta = H5Gcreate2(file, "/MetaData", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<std::uint16_t> values(n, 7);
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t ds = H5Dcreate2(file, "/Data/Tdata", H5T_NATIVE_UINT16, space, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(ds), H5Sclose(space);
  if (with_times) {
    std::vector<double> times(frames);
    for (hsize_t k = 0; k < frames; ++k) times[k] = 0.1 * k;
    space = H5Screate_simple(1, &frames, nullptr);
    ds = H5Dcreate2(file, "/MetaData/DomainValues", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                    H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, times.data());
    H5Dclose(ds), H5Sclose(space);
  }
  H5Gclose(meta), H5Gclose(data), H5Fclose(file);
}

fs::path shared(const std::string& rel) { return fs::path(INSPECT3D_SHARED_DATA) / rel; }

}  // namespace

TEST(Thermogram, ValidateRefusesDroppedFramesNanAndWrongSize) {
  Thermogram t = ramp(4, 3, 10, 0.1);
  EXPECT_NO_THROW(validate(t, "x"));
  Thermogram dropped = t;
  for (int k = 5; k < 10; ++k) dropped.times_s[k] += 0.1;  // frame 5 missing: a 0.2 s step
  EXPECT_NE(error_of([&] { validate(dropped, "cube.mat"); }).find("times_s[5]"), std::string::npos);
  Thermogram back = t;
  back.times_s[7] = back.times_s[6];
  EXPECT_NE(error_of([&] { validate(back, "f"); }).find("increase strictly"), std::string::npos);
  Thermogram nan = t;
  nan.values[2 * 12 + 1 * 4 + 3] = std::numeric_limits<float>::quiet_NaN();
  const std::string m = error_of([&] { validate(nan, "f"); });
  EXPECT_NE(m.find("frame 2 at x 3, y 1"), std::string::npos) << m;
  Thermogram short_values = t;
  short_values.values.pop_back();
  EXPECT_NE(error_of([&] { validate(short_values, "f"); }).find("values"), std::string::npos);
}

TEST(ThermogramDir, NpyRoundTripIsExactAndPngWithinHalfAStep) {
  Thermogram t = ramp(5, 4, 6, 0.02);
  t.pixel_mm = 0.25;
  t.camera = {{"K", {{1, 0, 2}, {0, 1, 2}, {0, 0, 1}}}};
  const fs::path npy = fresh_dir("npy");
  write_thermogram(npy, t, {FrameStorage::Npy});
  const Thermogram a = read_thermogram(npy);
  EXPECT_EQ(a.values, t.values);
  EXPECT_EQ(a.times_s, t.times_s);
  EXPECT_EQ(a.excitation.kind, ExcitationKind::Flash);
  EXPECT_DOUBLE_EQ(a.excitation.duration_s, 0.002);
  EXPECT_DOUBLE_EQ(a.pixel_mm, 0.25);
  EXPECT_EQ(a.camera, t.camera);

  const fs::path png = fresh_dir("png");
  write_thermogram(png, t, {FrameStorage::Png16});
  const Thermogram b = read_thermogram(png);
  // Values span 9.76 K over 65535 DN: quantization error at most half a DN (+ float rounding).
  const double half_step = 9.77 / 65535 / 2 + 1e-4;
  for (size_t i = 0; i < t.values.size(); ++i) ASSERT_NEAR(b.values[i], t.values[i], half_step);
}

TEST(ThermogramDir, MissingFieldsAndBadFramesAreInputErrors) {
  const fs::path d = fresh_dir("bad");
  write_thermogram(d, ramp(3, 3, 4, 0.1), {FrameStorage::Png16});
  nlohmann::json j = json_util::load_file(d / kManifestName);
  j["frames"]["files"][2] = "../escape.png";
  write_text_file(d / kManifestName, j.dump());
  EXPECT_NE(error_of([&] { (void)read_thermogram(d); }).find("frames.files[2]"), std::string::npos);
  j.erase("times_s");
  write_text_file(d / kManifestName, j.dump());
  EXPECT_NE(error_of([&] { (void)read_thermogram(d); }).find("times_s"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)read_thermogram(d / "none.hdf5"); }).find("none.hdf5"),
            std::string::npos);
}

TEST(MatThermogram, PmmaCubeHasTheReadmeLayout) {
  const fs::path p = shared("thermography/pmma_step_heating/sample32x32.mat");
  if (!fs::exists(p)) GTEST_SKIP() << "no shared data";
  const Thermogram t = read_thermogram(p);
  ASSERT_EQ(t.width, 96);
  ASSERT_EQ(t.height, 32);
  ASSERT_EQ(t.frames(), 250);
  EXPECT_DOUBLE_EQ(t.times_s[249], 49.8);  // k / 5 Hz
  EXPECT_EQ(t.excitation.kind, ExcitationKind::Step);
  // README §6a: values 291.3 .. 359.8; frame mean rises from 291.7 to 336.0.
  const auto [lo, hi] = std::minmax_element(t.values.begin(), t.values.end());
  EXPECT_NEAR(*lo, 291.3, 0.05);
  EXPECT_NEAR(*hi, 359.8, 0.05);
  double first = 0, last = 0;
  for (size_t i = 0; i < t.frame_pixels(); ++i) first += t.frame(0)[i], last += t.frame(249)[i];
  EXPECT_NEAR(first / t.frame_pixels(), 291.7, 0.05);
  EXPECT_NEAR(last / t.frame_pixels(), 336.0, 0.05);
}

TEST(PyThermoNdt, ExampleData2HasTheReadmeLayout) {
  const fs::path p = shared("thermography/pythermondt_sim/example-data2.hdf5");
  if (!fs::exists(p)) GTEST_SKIP() << "no shared data";
  const PyThermoNdtFile f = read_pythermondt(p);
  const Thermogram& t = f.thermogram;
  ASSERT_EQ(t.width, 100);
  ASSERT_EQ(t.height, 100);
  ASSERT_EQ(t.frames(), 1000);
  EXPECT_EQ(t.unit, "K");
  EXPECT_NEAR(t.times_s[1], 0.0323970, 1e-6);
  EXPECT_EQ(t.excitation.kind, ExcitationKind::Flash);
  EXPECT_NEAR(t.excitation.start_s, t.times_s[1], 1e-12);  // 1 at frame 1 only
  EXPECT_DOUBLE_EQ(t.excitation.duration_s, 0.02);         // t_p of SimulationParameter
  EXPECT_DOUBLE_EQ(t.pixel_mm, 0.2);                       // ds_lat
  const auto [lo, hi] = std::minmax_element(t.values.begin(), t.values.end());
  EXPECT_NEAR(*lo, 293.15, 0.01);
  EXPECT_NEAR(*hi, 321.28, 0.01);
  // Mask: 853 px, centroid row 73.0, col 57.2, rows 54..92, cols 42..72 (README §6b).
  int n = 0, rmin = 1000, rmax = -1;
  double sr = 0, sc = 0;
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c)
      if (f.defect_mask(c, r) > 0)
        ++n, sr += r, sc += c, rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  EXPECT_EQ(n, 853);
  EXPECT_NEAR(sr / n, 73.0, 0.06);
  EXPECT_NEAR(sc / n, 57.2, 0.06);
  EXPECT_EQ(rmin, 54);
  EXPECT_EQ(rmax, 92);
  EXPECT_FALSE(f.simulation_parameters.is_null());
}

TEST(PyThermoNdt, NotHdf5AndMissingDatasetsAreInputErrors) {
  const fs::path d = fresh_dir("h5");
  fs::create_directories(d);
  write_text_file(d / "fake.hdf5", "not hdf5 at all");
  EXPECT_NE(error_of([&] { (void)read_pythermondt(d / "fake.hdf5"); }).find("not an HDF5 file"),
            std::string::npos);
  write_h5(d / "ok.hdf5", {3, 4, 5}, true, 5);
  const Thermogram ok = read_pythermondt(d / "ok.hdf5").thermogram;
  EXPECT_EQ(ok.unit, "counts");  // no LookUpTable
  EXPECT_EQ(ok.width, 4);
  EXPECT_FLOAT_EQ(ok.at(3, 2, 4), 7.0f);
  write_h5(d / "no_times.hdf5", {3, 4, 5}, false, 5);
  const std::string m1 = error_of([&] { (void)read_pythermondt(d / "no_times.hdf5"); });
  EXPECT_NE(m1.find("/MetaData/DomainValues: dataset missing"), std::string::npos) << m1;
  write_h5(d / "rank2.hdf5", {3, 4}, true, 5);
  const std::string m2 = error_of([&] { (void)read_pythermondt(d / "rank2.hdf5"); });
  EXPECT_NE(m2.find("/Data/Tdata: rank 2"), std::string::npos) << m2;
  write_h5(d / "short_times.hdf5", {3, 4, 5}, true, 4);
  const std::string m3 = error_of([&] { (void)read_pythermondt(d / "short_times.hdf5"); });
  EXPECT_NE(m3.find("DomainValues: 4 elements, expected 5"), std::string::npos) << m3;
}
