#pragma once
// A thermogram: the frames an IR camera recorded after (or during) a thermal excitation.
//
//   Thermogram t = read_thermogram("part.thermo");      // thermo/thermogram_io.hpp
//   float v = t.at(x, y, k);                            // pixel (x, y) of frame k, in t.unit
//
// Frames are stored frame after frame, each row-major (frame k is an image of width x height),
// so a frame is one contiguous block: values[(k * height + y) * width + x]. Processing that works
// on the time series of each pixel (PPT, TSR, PCT) gathers blocks of pixels itself.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"

namespace inspect3d::thermo {

enum class ExcitationKind { None, Flash, Step };

[[nodiscard]] std::string to_string(ExcitationKind kind);
/// "none", "flash" or "step"; InputError naming `where` and `field` otherwise.
[[nodiscard]] ExcitationKind excitation_kind_from(const std::string& text, const std::string& where,
                                                  const std::string& field);

/// How the part was heated. Times are on the frames' clock (s).
struct Excitation {
  ExcitationKind kind = ExcitationKind::None;
  double start_s = 0.0;     ///< heating begins
  double duration_s = 0.0;  ///< flash length, or step length (the whole record for a step on)
};

struct Thermogram {
  int width = 0;
  int height = 0;
  std::vector<float> values;    ///< frame-major, see the file comment
  std::vector<double> times_s;  ///< one per frame, strictly increasing, evenly spaced
  std::string unit = "K";       ///< "K" or "counts" (raw camera values)
  Excitation excitation;
  double pixel_mm = 0.0;  ///< size of a pixel on the part, 0 when unknown
  nlohmann::json camera;  ///< IR intrinsics / pose when known; kept verbatim, not yet used
  std::string source;     ///< where it was read from (file name), for messages

  [[nodiscard]] int frames() const { return static_cast<int>(times_s.size()); }
  [[nodiscard]] size_t frame_pixels() const {
    return static_cast<size_t>(width) * static_cast<size_t>(height);
  }
  [[nodiscard]] const float* frame(int k) const { return values.data() + k * frame_pixels(); }
  [[nodiscard]] float* frame(int k) { return values.data() + k * frame_pixels(); }
  [[nodiscard]] float at(int x, int y, int k) const {
    return frame(k)[static_cast<size_t>(y) * width + x];
  }
  /// Frame k as an image (a copy).
  [[nodiscard]] ImageF frame_image(int k) const;
  /// Mean frame period (s): (t_last - t_first) / (frames - 1).
  [[nodiscard]] double frame_period_s() const;
};

/// Bounds applied to every thermogram read (before allocating) and validated.
inline constexpr int kMaxThermogramFrames = 100000;
inline constexpr std::size_t kMaxThermogramSamples = std::size_t{1} << 31;  // 8 GiB of float

/// Throws InputError naming `where` (the file) when the thermogram is inconsistent: sizes out of
/// bounds (field "width/height", "frames"), values.size() != width*height*frames ("values"), a
/// non-finite value ("values", frame and pixel named), fewer than 2 frames, times not strictly
/// increasing ("times_s[k]"), a frame step off the median step by more than 10 % (a dropped or
/// doubled frame: "times_s[k]"), an unknown unit ("unit"), or a non-finite or negative
/// excitation time ("excitation").
void validate(const Thermogram& t, const std::string& where);

/// Checks a size read from a file before anything is allocated for it (InputError naming
/// `where` and `field`).
void check_cube_size(long long width, long long height, long long frames, const std::string& where,
                     const std::string& field);

/// dT/dt by forward differences, frame k at the midpoint (t_k + t_k+1) / 2 (N - 1 frames, unit
/// "K/s" or "counts/s" is not tracked: `unit` is kept). For a step, the derivative of the step
/// response is the impulse (flash) response of the same linear conduction problem, so the
/// result's excitation becomes a flash at the step's start: flash processing applies to it.
[[nodiscard]] Thermogram time_derivative(const Thermogram& t);

/// The sub-rectangle [x0, x0 + w) x [y0, y0 + h) of every frame (asserts that it lies inside).
[[nodiscard]] Thermogram crop(const Thermogram& t, int x0, int y0, int w, int h);

}  // namespace inspect3d::thermo
