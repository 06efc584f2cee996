#include "inspect3d/inspect/verdict.hpp"

#include <algorithm>
#include <cmath>

#include "inspect3d/core/error.hpp"

namespace inspect3d::inspect {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Conforms:
      return "conforms";
    case Verdict::DoesNotConform:
      return "does_not_conform";
    case Verdict::Undecided:
      return "undecided";
  }
  return "unknown";
}

Verdict decide(double value, double sigma, const ToleranceBand& t, const VerdictParams& p) {
  if (!std::isfinite(p.coverage_k) || p.coverage_k < 0.0)
    throw input_error("VerdictParams", "coverage_k",
                      "must be finite and >= 0, got " + std::to_string(p.coverage_k));
  if (!std::isfinite(t.lower_mm) || !std::isfinite(t.upper_mm) || t.lower_mm >= t.upper_mm)
    throw input_error("verdict", "tolerance", "needs finite lower < upper");
  if (!std::isfinite(value)) throw input_error("verdict", "value", "not finite");
  if (!std::isfinite(sigma) || sigma < 0.0)
    throw input_error("verdict", "sigma", "must be finite and >= 0, got " + std::to_string(sigma));
  const double u = p.coverage_k * sigma;
  if (value - u > t.upper_mm || value + u < t.lower_mm) return Verdict::DoesNotConform;
  if (value - u > t.lower_mm && value + u < t.upper_mm) return Verdict::Conforms;
  return Verdict::Undecided;
}

Verdict decide(const Defect& d, const ToleranceBand& t, const VerdictParams& p) {
  return decide(d.peak_deviation.value, d.peak_deviation.sigma, t, p);
}

PartVerdict judge_part(std::vector<Verdict> defect_verdicts, reg::RegistrationStatus alignment) {
  PartVerdict r;
  r.defects = std::move(defect_verdicts);
  const auto failing = std::count(r.defects.begin(), r.defects.end(), Verdict::DoesNotConform);
  const auto undecided = std::count(r.defects.begin(), r.defects.end(), Verdict::Undecided);
  const bool aligned = alignment == reg::RegistrationStatus::Ok;
  if (failing > 0) {
    r.verdict = Verdict::DoesNotConform;
    r.reason = std::to_string(failing) + " defect(s) out of tolerance beyond their uncertainty";
    if (!aligned) r.reason += std::string(" (alignment: ") + reg::to_string(alignment) + ")";
  } else if (!aligned) {
    r.verdict = Verdict::Undecided;
    r.reason = std::string("alignment not trustworthy: ") + reg::to_string(alignment);
  } else if (undecided > 0) {
    r.verdict = Verdict::Undecided;
    r.reason = std::to_string(undecided) + " defect(s) whose uncertainty straddles the tolerance";
  } else {
    r.verdict = Verdict::Conforms;
    r.reason = "no defect exceeds the tolerance";
  }
  return r;
}

PartVerdict judge_part(const std::vector<Defect>& defects, reg::RegistrationStatus alignment,
                       const ToleranceBand& t, const VerdictParams& p) {
  std::vector<Verdict> v;
  v.reserve(defects.size());
  for (const Defect& d : defects) v.push_back(decide(d, t, p));
  return judge_part(std::move(v), alignment);
}

}  // namespace inspect3d::inspect
