// The study spec's fit section: form choice, and bad values refused with the field's JSON pointer and limit.
#include <gtest/gtest.h>

#include "common/validation.hpp"
#include "study/study_spec.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

// The reason given for `pointer`, or "" when that field was not named.
std::string reason_for(const nlohmann::json& spec, const std::string& pointer) {
  try {
    parse_study_spec(spec);
  } catch (const ValidationError& e) {
    for (const auto& f : e.errors())
      if (f.pointer == pointer) return f.reason;
  }
  return "";
}

nlohmann::json with_fit(nlohmann::json fit) {
  auto j = testing::small_study();
  j["fit"] = std::move(fit);
  return j;
}

TEST(FitSpec, FormDefaultsToPowerLawAndAcceptsEachChoice) {
  EXPECT_EQ(parse_study_spec(testing::small_study()).fit.forms, std::vector{pbm::EffectivenessForm::PowerLaw});
  EXPECT_EQ(parse_study_spec(with_fit({{"form", "saturating"}})).fit.forms, std::vector{pbm::EffectivenessForm::Saturating});
  EXPECT_EQ(parse_study_spec(with_fit({{"form", "auto"}})).fit.forms,
            (std::vector{pbm::EffectivenessForm::PowerLaw, pbm::EffectivenessForm::Saturating, pbm::EffectivenessForm::SplitPowerLaw}));
  EXPECT_EQ(parse_study_spec(with_fit({{"form", "split_power_law"}})).fit.forms, std::vector{pbm::EffectivenessForm::SplitPowerLaw});
  EXPECT_EQ(parse_study_spec(with_fit({{"form", "power_law"}, {"kappa0", -2.0}})).fit.kappa0, -2.0);
}

TEST(FitSpec, BadFitFieldsAreNamedWithTheirLimit) {
  EXPECT_NE(reason_for(with_fit({{"form", "cubic"}}), "/fit/form").find("\"auto\""), std::string::npos);
  // The saturating form needs κ >= 0 (κ < 0 lets its denominator reach 0); the power law takes either sign.
  EXPECT_NE(reason_for(with_fit({{"form", "saturating"}, {"kappa0", -1.0}}), "/fit/kappa0").find("[0, 99]"),
            std::string::npos);
  EXPECT_EQ(reason_for(with_fit({{"form", "auto"}, {"kappa0", -1.0}}), "/fit/kappa0"), "");
  EXPECT_NE(reason_for(with_fit({{"omega0", 11.0}}), "/fit/omega0").find("[0, 10]"), std::string::npos);
  EXPECT_NE(reason_for(with_fit({{"shape", 1}}), "/fit/shape"), "");
}

}  // namespace
}  // namespace millkin::study
