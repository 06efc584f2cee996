// End-to-end structured-light speed: decode + triangulate one 1280x960 gray_phase capture (white,
// black, 5 Gray bits + inverses, 4-step phase of period 32 px on x; 16 frames) into the organized
// cloud, as a scanner does capture after capture: decode_into / triangulate reuse their buffers,
// the camera rays are built once per rig (outside the timed loop), and the decoder gets the rig
// camera's sensor model for sigma_up exactly as reconstruct() does (decode_params_for).
//
// The frames come from the virtual scanner (sim::CaptureRenderer, 4 rays per pixel, sensor noise
// and camera defocus on) looking at a 90 x 70 mm matte plane at z = 0 that fills the camera view
// of the default rig; rendered once per program run, not timed.
//   BM_Pipeline        decode + triangulate; args: distortion (0 = default_rig(), 1 = the
//                      triangulation tests' distorted_rig(): Brown-Conrady on camera and
//                      projector), threads. Counters: points, points_per_s (wall), decode_ms and
//                      triangulate_ms (wall, mean per capture), cpu_ms (process CPU per capture,
//                      all threads: the fair number on a shared machine).
//   BM_GrayCodeXY      sl::decode of the gray_code x+y capture (40 frames, 1 px stripes) of the
//                      same scene and rig.
//   BM_OpenCVGetProjPixel  OpenCV 4.6 GrayCodePattern::getProjPixel for every pixel of the same
//                      Gray-code render, frames reordered into OpenCV's pattern order (each OpenCV
//                      pattern is matched to the FrameSpec that renders the identical projector
//                      image): the peer for the ratio.
// Run (one command line): build-speed/bench/pipeline_bench --benchmark_repetitions=5
//          --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/structured_light.hpp>
#include <stdexcept>

#include "../tests/sl/triangulation_fixture.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/sim/renderer.hpp"
#include "inspect3d/sim/scenes.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/triangulation.hpp"

using namespace inspect3d;

namespace {

double process_cpu_seconds() {  // all threads, user + system
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SequenceSpec sequence(const std::string& family) {
  SequenceSpec s;
  s.family = family;
  s.projector_width = 640;
  s.projector_height = 480;
  if (family == "gray_code") s.axes = {Axis::X, Axis::Y};
  return s;
}

struct Setup {
  Rig rig;
  SequenceSpec phase_spec, gray_spec;
  std::vector<ImageF> phase_frames, gray_frames;  ///< DN as float, canonical order
  std::vector<FrameSpec> gray_specs;
  sl::CameraRays rays;
};

std::vector<ImageF> render(const sim::CaptureRenderer& r, const std::vector<FrameSpec>& frames) {
  sim::RenderResult res = r.start_result();
  for (size_t i = 0; i < frames.size(); ++i) r.render_frame(static_cast<int>(i), frames[i], res);
  return to_float_frames(res.cameras[0].frames);
}

const Setup& setup(bool distortion) {
  static Setup cache[2];
  Setup& s = cache[distortion];
  if (!s.phase_frames.empty()) return s;
  s.rig = distortion ? test::distorted_rig() : default_rig();
  sim::PlaneParams plane;
  plane.size = {90.0, 70.0};  // larger than the ~52 x 39 mm field: every camera pixel sees it
  static const sim::Scene scene = sim::make_plane_scene(plane);
  const sim::CaptureRenderer renderer(scene, s.rig, sim::RenderSettings{});
  s.phase_spec = sequence("gray_phase");
  s.gray_spec = sequence("gray_code");
  s.phase_frames = render(renderer, make_frames(s.phase_spec));
  s.gray_specs = make_frames(s.gray_spec);
  s.gray_frames = render(renderer, s.gray_specs);
  s.rays = sl::make_camera_rays(s.rig.cameras[0].device.model);
  return s;
}

sl::DecodeParams decode_params(const Setup& s, int threads) {
  sl::DecodeParams p;  // what reconstruct's decode_params_for gives an 8-bit camera
  p.sensor = s.rig.cameras[0].sensor;
  p.threads = threads;
  return p;
}

void BM_Pipeline(benchmark::State& state) {
  const Setup& s = setup(state.range(0) != 0);
  const int threads = static_cast<int>(state.range(1));
  const sl::DecodeParams dp = decode_params(s, threads);
  sl::TriangulationParams tp;
  tp.threads = threads;
  sl::ProjectorMap map;
  sl::TriangulationResult tri;
  double decode_s = 0, tri_s = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sl::decode_into(s.phase_frames, s.phase_spec, dp, map);
    decode_s += seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    sl::triangulate(map, s.rig.cameras[0].device, s.rig.projector.device, s.rays, tp, tri);
    tri_s += seconds_since(t1);
    benchmark::DoNotOptimize(tri.cloud.positions.data());
  }
  const double n = static_cast<double>(state.iterations());
  const double points = static_cast<double>(tri.stats.triangulated);
  state.counters["points"] = points;
  state.counters["points_per_s"] =
      benchmark::Counter(points, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["decode_ms"] = 1e3 * decode_s / n;
  state.counters["triangulate_ms"] = 1e3 * tri_s / n;
  state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / n;
}

void BM_GrayCodeXY(benchmark::State& state) {
  const Setup& s = setup(false);
  const sl::DecodeParams dp = decode_params(s, static_cast<int>(state.range(0)));
  sl::ProjectorMap map;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    sl::decode_into(s.gray_frames, s.gray_spec, dp, map);
    benchmark::DoNotOptimize(map.up.pixels.data());
  }
  const double px = static_cast<double>(map.width) * map.height;
  state.counters["valid%"] = 100.0 * static_cast<double>(map.count_valid()) / px;
  state.counters["cpu_ms"] =
      1e3 * (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
}

cv::Mat to_mat(const ImageF& f) {
  cv::Mat m(f.height, f.width, CV_8U);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) m.at<std::uint8_t>(y, x) = cv::saturate_cast<uchar>(f(x, y));
  return m;
}

// Index of the FrameSpec whose projector image equals OpenCV's pattern `p` (thresholded at 128).
size_t matching_frame(const cv::Mat& p, const std::vector<FrameSpec>& specs) {
  for (size_t i = 0; i < specs.size(); ++i) {
    if (specs[i].kind != FrameSpec::Kind::GrayBit) continue;
    const ImageF img = render_frame(specs[i], p.cols, p.rows, 8);
    bool same = true;
    for (int y = 0; y < p.rows && same; ++y)
      for (int x = 0; x < p.cols && same; ++x)
        same = (img(x, y) > 0.5f) == (p.at<std::uint8_t>(y, x) > 128);
    if (same) return i;
  }
  throw std::runtime_error(
      "an OpenCV Gray-code pattern matches no frame of the gray_code sequence");
}

struct OpenCVFrames {
  cv::Ptr<cv::structured_light::GrayCodePattern> gc;
  std::vector<cv::Mat> patterns;  ///< camera images in OpenCV's pattern order
};

const OpenCVFrames& opencv_frames() {
  static OpenCVFrames c;
  if (c.gc) return c;
  const Setup& s = setup(false);
  cv::structured_light::GrayCodePattern::Params prm;
  prm.width = 640;
  prm.height = 480;
  c.gc = cv::structured_light::GrayCodePattern::create(prm);
  std::vector<cv::Mat> proj;
  c.gc->generate(proj);
  for (const cv::Mat& p : proj)
    c.patterns.push_back(to_mat(s.gray_frames[matching_frame(p, s.gray_specs)]));
  return c;
}

void BM_OpenCVGetProjPixel(benchmark::State& state) {
  const OpenCVFrames& c = opencv_frames();
  size_t decoded = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    decoded = 0;
    cv::Point pp;
    for (int y = 0; y < c.patterns[0].rows; ++y)
      for (int x = 0; x < c.patterns[0].cols; ++x)
        decoded += !c.gc->getProjPixel(c.patterns, x, y, pp);
    benchmark::DoNotOptimize(decoded);
  }
  const double px = static_cast<double>(c.patterns[0].total());
  state.counters["valid%"] = 100.0 * static_cast<double>(decoded) / px;
  state.counters["cpu_ms"] =
      1e3 * (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_Pipeline)
    ->ArgNames({"distortion", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GrayCodeXY)->ArgName("threads")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCVGetProjPixel)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

BENCHMARK_MAIN();
