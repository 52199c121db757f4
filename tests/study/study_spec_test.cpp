#include "study/study_spec.hpp"

#include <gtest/gtest.h>

#include "common/validation.hpp"
#include "study/study_process.hpp"

#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

std::vector<FieldError> errors_of(const nlohmann::json& j) {
  try {
    parse_study_spec(j);
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

bool names(const std::vector<FieldError>& errors, const std::string& pointer) {
  for (const auto& e : errors)
    if (e.pointer == pointer) return true;
  return false;
}

TEST(StudySpec, ParsesTheSmallStudyAndAddsMonoBedsFirst) {
  const StudySpec s = parse_study_spec(testing::small_study());
  ASSERT_EQ(s.class_diameters.size(), 3u);
  // Mono beds of the three classes in use, then 3 binary beds, then the ternary one.
  ASSERT_EQ(s.beds.size(), 7u);
  EXPECT_EQ(s.beds[0].family, BedFamily::Mono);
  EXPECT_EQ(s.beds[2].name, "mono-2");
  EXPECT_EQ(s.beds[3].family, BedFamily::Binary);
  EXPECT_DOUBLE_EQ(s.beds[4].mass_fractions[2], 0.5);
  EXPECT_EQ(s.beds[6].name, "t");
  EXPECT_EQ(s.dem.fidelity.name, "draft");
  EXPECT_EQ(s.replicates.max_replicates, 40u);  // the spec overrides the preset
  EXPECT_EQ(s.replicates.min_replicates, 3u);
  EXPECT_EQ(s.breakage.form, breakage::RateForm::Rate);
  EXPECT_TRUE(s.breakage.contacts.counts(dem::ContactKind::ParticlePlate));
}

TEST(StudySpec, EveryBadFieldIsNamedByItsPointer) {
  auto j = testing::small_study();
  j["class_diameters"][1] = 0.005;                 // not decreasing
  j["breakage"]["f_mat"] = -1.0;                   // must be > 0
  j["breakage"]["contacts"] = {"ball_particle", "ball_ball"};
  j["dem"]["ball"]["impact_speed"] = 0.0;          // must be > 0
  j["dem"]["colour"] = "red";                      // unknown
  j["beds"]["binary"][0]["fines_fractions"][1] = 1.0;  // a mono bed, not binary
  j["beds"]["ternary"][0]["mass_fractions"] = {0.5, 0.5, 0.5};
  j["replicates"]["max"] = 2;                      // below min
  j["dem"]["settle_contact_fraction_scale"] = 0.0;  // must be > 0
  j["surprise"] = 1;
  const auto e = errors_of(j);
  for (const char* p : {"/class_diameters/1", "/breakage/f_mat", "/breakage/contacts/1", "/dem/ball/impact_speed",
                        "/dem/colour", "/beds/binary/0/fines_fractions/1", "/beds/ternary/0/mass_fractions",
                        "/replicates/max", "/dem/settle_contact_fraction_scale", "/surprise"})
    EXPECT_TRUE(names(e, p)) << p;
  if (HasFailure())
    for (const auto& err : e) ADD_FAILURE() << err.pointer << ": " << err.reason;
  // The reason names the limit.
  for (const auto& err : e)
    if (err.pointer == "/breakage/f_mat") { EXPECT_NE(err.reason.find("> 0"), std::string::npos) << err.reason; }
    else if (err.pointer == "/dem/settle_contact_fraction_scale") {
      EXPECT_NE(err.reason.find("(0, 10]"), std::string::npos) << err.reason;
    }
}

TEST(StudySpec, BedMassOrHeightExactlyOne) {
  auto j = testing::small_study();
  j["dem"]["bed_height"] = 0.01;
  EXPECT_TRUE(names(errors_of(j), "/dem/bed_mass"));
  j["dem"].erase("bed_mass");
  EXPECT_EQ(parse_study_spec(j).dem.target, BedTarget::SameHeight);
}

TEST(StudySpec, FromPbmNeedsThePbmSection) {
  auto j = testing::small_study();
  j["beds"]["polydisperse"] = {{{"name", "p"}, {"from_pbm_time", 10.0}}};
  EXPECT_TRUE(names(errors_of(j), "/beds/polydisperse/0/from_pbm_time"));
}

// The study's largest bed (the finest class's mono bed) is checked before any impact runs.
TEST(StudySpec, AStudyWhoseFinestMonoBedIsTooLargeIsRefusedAtBedMass) {
  auto j = testing::small_study();
  j["dem"]["lateral_size"] = 2.0;
  j["dem"]["bed_mass"] = 20.0;  // 20 kg of 1 mm glass: 1.5e7 particles
  try {
    validate_spec(j);
    FAIL() << "accepted";
  } catch (const ValidationError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors()[0].pointer, "/dem/bed_mass");
    EXPECT_NE(e.errors()[0].reason.find("mono-2"), std::string::npos) << e.errors()[0].reason;
    EXPECT_NE(e.errors()[0].reason.find("at most 2000000"), std::string::npos) << e.errors()[0].reason;
  }
  EXPECT_NO_THROW(validate_spec(testing::small_study()));
}

}  // namespace
}  // namespace millkin::study
