// build_model: coarse thread (every view onto the previous one) -> bounded queue -> fine thread
// (each keyframe onto the previous keyframe, model_edge.cpp), then loop closures, pose graph and
// fusion (model_finish.cpp).
#include "inspect3d/register/model.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "inspect3d/core/error.hpp"
#include "model_internal.hpp"

namespace inspect3d::reg {
namespace {

struct FineJob {
  int keyframe = 0;  ///< index into keyframes (>= 1)
  int view = 0, previous_view = 0;
  Eigen::Isometry3d init;  ///< previous keyframe from this one (coarse chain)
};

// A bounded FIFO: the coarse thread blocks when the fine thread falls behind (back-pressure,
// never a dropped keyframe); close() ends the consumer's loop.
class JobQueue {
 public:
  explicit JobQueue(size_t capacity) : capacity_(std::max<size_t>(1, capacity)) {}
  void push(FineJob job) {
    std::unique_lock lock(m_);
    not_full_.wait(lock, [&] { return q_.size() < capacity_; });
    q_.push_back(job);
    not_empty_.notify_one();
  }
  std::optional<FineJob> pop() {
    std::unique_lock lock(m_);
    not_empty_.wait(lock, [&] { return !q_.empty() || closed_; });
    if (q_.empty()) return std::nullopt;
    FineJob j = q_.front();
    q_.pop_front();
    not_full_.notify_one();
    return j;
  }
  void close() {
    std::lock_guard lock(m_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable not_full_, not_empty_;
  std::deque<FineJob> q_;
  size_t capacity_;
  bool closed_ = false;
};

double motion_amount(const Eigen::Isometry3d& T, double length_mm) {
  return Eigen::AngleAxisd(T.linear()).angle() + T.translation().norm() / length_mm;
}

struct CoarseChain {
  std::vector<Eigen::Isometry3d> keyframe_from_view;  ///< per view, to its keyframe's frame
  std::vector<int> keyframe_of_view;                  ///< index into keyframes, -1 = lost
  std::vector<int> keyframes;
  std::vector<Eigen::Isometry3d> init;  ///< per keyframe: previous keyframe from it
  std::string reason;
};

// The coarse thread's body: runs in the calling thread (progress callbacks stay there) and
// hands keyframes to the fine thread through `queue`.
CoarseChain run_coarse(std::vector<View>& views, const ModelParams& p, JobQueue& queue,
                       const ModelProgress& progress) {
  CoarseChain c;
  const int n = static_cast<int>(views.size());
  c.keyframe_from_view.assign(views.size(), Eigen::Isometry3d::Identity());
  c.keyframe_of_view.assign(views.size(), -1);
  c.keyframes = {0};
  c.init = {Eigen::Isometry3d::Identity()};
  c.keyframe_of_view[0] = 0;
  PairwiseParams coarse = p.pairwise;
  coarse.fine = false;
  int last = 0;  // last view with a pose
  for (int v = 1; v < n; ++v) {
    PairwiseResult r = register_views(views[v], views[last], coarse);
    if (!r.result.trustworthy()) {
      c.reason +=
          views[v].name + ": coarse " + to_string(r.result.status) + " (" + r.result.reason + "); ";
      if (progress) progress(v + 1, n, "coarse: view " + std::to_string(v) + " lost");
      continue;
    }
    const int key = c.keyframe_of_view[last];
    const Eigen::Isometry3d key_from_v = c.keyframe_from_view[last] * r.result.target_from_source;
    c.keyframe_of_view[v] = key;
    c.keyframe_from_view[v] = key_from_v;
    last = v;
    if (motion_amount(key_from_v, p.motion_length_mm) >= p.keyframe_motion) {
      const int k = static_cast<int>(c.keyframes.size());
      queue.push({k, v, c.keyframes.back(), key_from_v});
      c.keyframes.push_back(v);
      c.init.push_back(key_from_v);
      c.keyframe_of_view[v] = k;
      c.keyframe_from_view[v] = Eigen::Isometry3d::Identity();
    }
    if (progress)
      progress(v + 1, n, "coarse + fine: " + std::to_string(c.keyframes.size()) + " keyframes");
  }
  return c;
}

}  // namespace

ModelResult build_model(std::vector<View>& views, const ModelParams& p,
                        const ModelProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (views.size() < 2)
    throw InputError("model: needs at least 2 views, got " + std::to_string(views.size()));
  for (auto& v : views)
    if (!v.cloud.has_normals()) {
      cloud::NormalParams np = p.pairwise.normals;
      np.viewpoint = v.viewpoint();
      cloud::estimate_normals(v.cloud, np);
    }
  // Fine thread: keyframe k onto keyframe k-1 through register_views' full path, checked against
  // the coarse chain's pose (register_model_edge, model_edge.cpp).
  JobQueue queue(p.queue_capacity);
  std::vector<ModelEdge> chain_edges;
  std::mutex edges_mutex;
  std::thread fine([&] {
    while (auto job = queue.pop()) {
      ModelEdge e = register_model_edge(views[job->view], views[job->previous_view], job->keyframe,
                                        job->keyframe - 1, job->init, p);
      std::lock_guard lock(edges_mutex);
      chain_edges.push_back(e);
    }
  });
  CoarseChain chain;
  try {
    chain = run_coarse(views, p, queue, progress);
  } catch (...) {
    queue.close();
    fine.join();
    throw;
  }
  queue.close();
  fine.join();
  std::sort(chain_edges.begin(), chain_edges.end(),
            [](const auto& a, const auto& b) { return a.from < b.from; });
  return detail::finish_model(views, p, chain.keyframes, chain.init, chain.keyframe_of_view,
                              chain.keyframe_from_view, std::move(chain_edges), chain.reason, t0,
                              progress);
}

}  // namespace inspect3d::reg
