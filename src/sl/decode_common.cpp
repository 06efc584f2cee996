#include "sl/decode_common.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/sl/phase_shift.hpp"

namespace inspect3d::sl::detail {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string size_str(const ImageF& f) {
  return std::to_string(f.width) + "x" + std::to_string(f.height);
}
}  // namespace

FrameLayout prepare_layout(const std::vector<ImageF>& frames, const SequenceSpec& spec) {
  const std::vector<FrameSpec> specs = make_frames(spec);
  if (frames.size() != specs.size())
    throw InputError("decode: sequence '" + spec.family + "' has " + std::to_string(specs.size()) +
                     " frames but " + std::to_string(frames.size()) + " were given");
  if (frames[0].width <= 0 || frames[0].height <= 0)
    throw InputError("decode: frame 0 is empty (" + size_str(frames[0]) + ")");
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].same_size(frames[0]))
      throw InputError("decode: frame " + std::to_string(i) + " (" + specs[i].role + ") is " +
                       size_str(frames[i]) + " but frame 0 is " + size_str(frames[0]));
    if (frames[i].pixels.size() != static_cast<size_t>(frames[i].width) * frames[i].height)
      throw InputError("decode: frame " + std::to_string(i) +
                       " has a pixel buffer of the wrong size");
  }
  return layout_frames(spec, specs);
}

ProjectorMap empty_map(int w, int h, const SequenceSpec& spec) {
  ProjectorMap m;
  m.width = w;
  m.height = h;
  for (Axis a : spec.axes) (a == Axis::X ? m.has_up : m.has_vp) = true;
  m.up = ImageF(w, h, kNaN);
  m.vp = ImageF(w, h, kNaN);
  m.sigma_up = ImageF(w, h, kNaN);
  m.sigma_vp = ImageF(w, h, kNaN);
  m.valid = ImageU8(w, h, 0);
  m.texture = ImageF(w, h, 0.0f);
  m.modulation = ImageF(w, h, 0.0f);
  return m;
}

namespace {
template <typename T>
void size_to(Image<T>& img, int w, int h) {
  if (!img.same_size(w, h) || img.pixels.size() != static_cast<size_t>(w) * h) img = Image<T>(w, h);
}
}  // namespace

void prepare_map(ProjectorMap& m, int w, int h, const SequenceSpec& spec) {
  m.width = w;
  m.height = h;
  m.has_up = m.has_vp = false;
  for (Axis a : spec.axes) (a == Axis::X ? m.has_up : m.has_vp) = true;
  for (auto [coded, coord, sigma] :
       {std::tuple{m.has_up, &m.up, &m.sigma_up}, std::tuple{m.has_vp, &m.vp, &m.sigma_vp}}) {
    if (coded) {
      size_to(*coord, w, h);
      size_to(*sigma, w, h);
    } else {
      *coord = ImageF();
      *sigma = ImageF();
    }
  }
  size_to(m.valid, w, h);
  size_to(m.texture, w, h);
  size_to(m.modulation, w, h);
  m.status.clear();
}

AxisTarget axis_target(ProjectorMap& m, Axis axis, bool first, ImageU8& second_valid) {
  ImageF& coord = axis == Axis::X ? m.up : m.vp;
  ImageF& sigma = axis == Axis::X ? m.sigma_up : m.sigma_vp;
  if (!first) size_to(second_valid, m.width, m.height);
  return {coord.pixels.data(),
          sigma.pixels.data(),
          first ? m.valid.pixels.data() : second_valid.pixels.data(),
          first ? m.texture.pixels.data() : nullptr,
          first ? m.modulation.pixels.data() : nullptr,
          m.width};
}

void finish_map(ProjectorMap& m, const ImageU8* second_valid, const DecodeParams& params) {
  if (second_valid != nullptr)
    for (size_t i = 0; i < m.valid.pixels.size(); ++i) m.valid.pixels[i] &= second_valid->pixels[i];
  if (m.count_valid() != 0) return;
  float best = 0.0f;
  for (float v : m.modulation.pixels) best = std::max(best, std::isfinite(v) ? v : 0.0f);
  m.status = "no valid pixels (highest modulation " + format_number(best, 3) +
             " DN; min_modulation_dn " + format_number(params.min_modulation_dn) + ")";
}

WrappedPhase wrapped_phase(const std::vector<ImageF>& frames, const PhaseSet& ps,
                           const AxisLayout& a, const NoiseModel& noise,
                           const DecodeParams& params) {
  const int w = frames[0].width, h = frames[0].height;
  WrappedPhase out{w,
                   h,
                   a.axis,
                   ps.period_px,
                   ImageF(w, h),
                   ImageF(w, h),
                   ImageF(w, h),
                   ImageF(w, h, kNaN),
                   ImageU8(w, h, 0),
                   ""};
  const float sat = static_cast<float>(params.saturation());
  const float scale = static_cast<float>(std::sqrt(2.0 / static_cast<double>(ps.frames.size())));
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rr) {
    std::vector<const float*> rows(ps.frames.size());
    std::vector<float> maxv(w), resid(ps.frames.size() >= 4 ? w : 0);
    for (int y = rr.begin(); y < rr.end(); ++y) {
      for (size_t k = 0; k < rows.size(); ++k) rows[k] = frames[ps.frames[k]].row(y);
      phase_shift_row(rows.data(), ps.shifts_rad, w,
                      {out.phase.row(y), out.modulation.row(y), out.mean.row(y), maxv.data(),
                       resid.empty() ? nullptr : resid.data()});
      for (int x = 0; x < w; ++x) {
        const float b = out.modulation(x, y);
        if (b < params.min_modulation_dn || maxv[x] >= sat) {
          out.phase(x, y) = kNaN;
          continue;
        }
        out.valid(x, y) = 1;
        out.sigma_phase(x, y) =
            scale * noise.sigma(out.mean(x, y), resid.empty() ? -1.0f : resid[x]) / b;
      }
    }
  });
  if (std::count(out.valid.pixels.begin(), out.valid.pixels.end(), 1) == 0)
    out.status = "no valid pixels";
  return out;
}

}  // namespace inspect3d::sl::detail
