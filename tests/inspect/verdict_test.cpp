// Guard-band decisions (ISO 14253-1 style): the truth table at and around the limits.
#include "inspect3d/inspect/verdict.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "inspect3d/core/error.hpp"

namespace inspect3d::inspect {
namespace {

using reg::RegistrationStatus;

Defect defect_with_peak(double value, double sigma) {
  Defect d;
  d.peak_deviation = {value, sigma};
  return d;
}

TEST(Verdict, GuardBandTruthTable) {
  const ToleranceBand tol = ToleranceBand::symmetric(0.05);
  // sigma 10 um, k = 2: U = 20 um. Conforms below 30 um, does not conform above 70 um.
  struct Row {
    double value;
    Verdict expected;
  };
  const Row rows[] = {
      {0.0, Verdict::Conforms},          {0.029, Verdict::Conforms},
      {-0.029, Verdict::Conforms},       {0.031, Verdict::Undecided},
      {0.05, Verdict::Undecided},        {0.069, Verdict::Undecided},
      {-0.069, Verdict::Undecided},      {0.071, Verdict::DoesNotConform},
      {-0.071, Verdict::DoesNotConform}, {1.0, Verdict::DoesNotConform},
  };
  for (const Row& r : rows) EXPECT_EQ(decide(r.value, 0.010, tol), r.expected) << r.value;
  // Without uncertainty the guard band vanishes; a larger k widens it.
  EXPECT_EQ(decide(0.049, 0.0, tol), Verdict::Conforms);
  EXPECT_EQ(decide(0.051, 0.0, tol), Verdict::DoesNotConform);
  EXPECT_EQ(decide(0.071, 0.010, tol, {3.0}), Verdict::Undecided);
  // Asymmetric band [-0.02, 0.1].
  const ToleranceBand asym{-0.02, 0.1};
  EXPECT_EQ(decide(0.07, 0.01, asym), Verdict::Conforms);
  EXPECT_EQ(decide(-0.01, 0.01, asym), Verdict::Undecided);
  EXPECT_EQ(decide(-0.05, 0.01, asym), Verdict::DoesNotConform);
}

TEST(Verdict, PartVerdictRules) {
  const ToleranceBand tol = ToleranceBand::symmetric(0.05);
  const Defect ok = defect_with_peak(0.02, 0.005);
  const Defect unsure = defect_with_peak(0.055, 0.005);
  const Defect bad = defect_with_peak(-0.1, 0.005);
  EXPECT_EQ(judge_part({}, RegistrationStatus::Ok, tol).verdict, Verdict::Conforms);
  EXPECT_EQ(judge_part({ok}, RegistrationStatus::Ok, tol).verdict, Verdict::Conforms);
  EXPECT_EQ(judge_part({ok, unsure}, RegistrationStatus::Ok, tol).verdict, Verdict::Undecided);
  const PartVerdict v = judge_part({ok, unsure, bad}, RegistrationStatus::Ok, tol);
  EXPECT_EQ(v.verdict, Verdict::DoesNotConform);
  ASSERT_EQ(v.defects.size(), 3u);
  EXPECT_EQ(v.defects[0], Verdict::Conforms);
  EXPECT_EQ(v.defects[1], Verdict::Undecided);
  EXPECT_EQ(v.defects[2], Verdict::DoesNotConform);
  // An untrustworthy alignment is never a pass, whatever the defects say.
  for (auto s : {RegistrationStatus::NotConverged, RegistrationStatus::LowOverlap,
                 RegistrationStatus::HighResidual, RegistrationStatus::IllConditioned,
                 RegistrationStatus::Ambiguous, RegistrationStatus::Failed}) {
    const PartVerdict p = judge_part({ok}, s, tol);
    EXPECT_EQ(p.verdict, Verdict::Undecided) << reg::to_string(s);
    EXPECT_NE(p.reason.find(reg::to_string(s)), std::string::npos);
    EXPECT_EQ(judge_part({}, s, tol).verdict, Verdict::Undecided);
    EXPECT_EQ(judge_part({bad}, s, tol).verdict, Verdict::DoesNotConform);
  }
}

TEST(Verdict, NamesAndBadInput) {
  EXPECT_STREQ(to_string(Verdict::Conforms), "conforms");
  EXPECT_STREQ(to_string(Verdict::DoesNotConform), "does_not_conform");
  EXPECT_STREQ(to_string(Verdict::Undecided), "undecided");
  EXPECT_STREQ(to_string(DefectKind::Dent), "dent");
  const ToleranceBand tol = ToleranceBand::symmetric(0.05);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)decide(nan, 0.01, tol), InputError);
  EXPECT_THROW((void)decide(0.0, nan, tol), InputError);
  EXPECT_THROW((void)decide(0.0, -0.01, tol), InputError);
  EXPECT_THROW((void)decide(0.0, 0.01, ToleranceBand::symmetric(0.0)), InputError);
  EXPECT_THROW((void)decide(0.0, 0.01, tol, {nan}), InputError);
  EXPECT_THROW((void)judge_part({defect_with_peak(0.0, nan)}, RegistrationStatus::Ok, tol),
               InputError);
}

}  // namespace
}  // namespace inspect3d::inspect
