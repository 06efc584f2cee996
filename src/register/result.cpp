#include "inspect3d/register/result.hpp"

namespace inspect3d::reg {

const char* to_string(RegistrationStatus s) {
  switch (s) {
    case RegistrationStatus::Ok:
      return "ok";
    case RegistrationStatus::NotConverged:
      return "not_converged";
    case RegistrationStatus::LowOverlap:
      return "low_overlap";
    case RegistrationStatus::HighResidual:
      return "high_residual";
    case RegistrationStatus::IllConditioned:
      return "ill_conditioned";
    case RegistrationStatus::Ambiguous:
      return "ambiguous";
    case RegistrationStatus::Failed:
      return "failed";
  }
  return "unknown";
}

}  // namespace inspect3d::reg
