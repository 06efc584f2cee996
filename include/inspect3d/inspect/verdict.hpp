#pragma once
// Conformance decisions with a guard band, in the manner of ISO 14253-1:2017 (decision rules for
// verifying conformity with specifications): a measured value y with expanded uncertainty
// U = k * sigma (k = 2, ~95 % coverage) conforms only when the whole interval [y - U, y + U] lies
// inside the tolerance band, does not conform only when it lies wholly outside, and otherwise the
// measurement cannot decide (the uncertainty straddles a limit). Neither side is favoured.
#include <string>
#include <vector>

#include "inspect3d/inspect/defects.hpp"
#include "inspect3d/register/result.hpp"

namespace inspect3d::inspect {

enum class Verdict { Conforms, DoesNotConform, Undecided };
[[nodiscard]] const char* to_string(Verdict v);

struct VerdictParams {
  double coverage_k = 2.0;  ///< U = coverage_k * sigma; finite, >= 0
};

/// One value against the band: Conforms when lower < y - U and y + U < upper; DoesNotConform
/// when y - U > upper or y + U < lower; else Undecided. InputError for a non-finite value or
/// sigma, sigma < 0, an invalid band or coverage_k.
[[nodiscard]] Verdict decide(double value_mm, double sigma_mm, const ToleranceBand& tolerance,
                             const VerdictParams& params = {});

/// A defect is judged on its peak deviation (the most extreme value of the region) and its
/// 1-sigma.
[[nodiscard]] Verdict decide(const Defect& defect, const ToleranceBand& tolerance,
                             const VerdictParams& params = {});

struct PartVerdict {
  Verdict verdict = Verdict::Undecided;
  std::vector<Verdict> defects;  ///< one per input defect, same order
  std::string reason;            ///< one sentence for a user
};

/// DoesNotConform if any defect does; else Undecided if any defect is undecided or the alignment
/// is not trustworthy (an untrustworthy alignment is never a pass: the deviations themselves may
/// be wrong, so even "does not conform" from it is reported, but "conforms" never); else Conforms.
[[nodiscard]] PartVerdict judge_part(const std::vector<Defect>& defects,
                                     reg::RegistrationStatus alignment,
                                     const ToleranceBand& tolerance,
                                     const VerdictParams& params = {});

/// The same from verdicts already decided per defect (e.g. each against its region's band).
[[nodiscard]] PartVerdict judge_part(std::vector<Verdict> defect_verdicts,
                                     reg::RegistrationStatus alignment);

}  // namespace inspect3d::inspect
