// The spec reader: each field kind accepts what its limits allow, refuses the rest with the field's pointer
// and a reason naming the limit, and an object refuses the keys nobody read.
#include "common/spec_reader.hpp"

#include <map>

#include <gtest/gtest.h>

namespace millkin {
namespace {

using nlohmann::json;

// The errors collected so far, by pointer.
std::map<std::string, std::string> reasons(const FieldErrors& errors) {
  std::map<std::string, std::string> m;
  try {
    errors.throw_if_any();
  } catch (const ValidationError& e) {
    for (const auto& f : e.errors()) m[f.pointer] = f.reason;
  }
  return m;
}

TEST(FormatNumber, ShowsTenSignificantDigits) {
  EXPECT_EQ(format_number(1e6), "1000000");
  EXPECT_EQ(format_number(1e13), "1e+13");
  EXPECT_EQ(format_number(0.0001), "0.0001");
  EXPECT_EQ(format_number(-0.99), "-0.99");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(format_number(1.0 + 2e-12), "1");
  EXPECT_EQ(format_number(1.0 + 2e-12, 17), "1.000000000002");
}

TEST(ChildPointer, EscapesTildeAndSlash) {
  EXPECT_EQ(child_pointer("/materials", "a/b~c"), "/materials/a~1b~0c");
  EXPECT_EQ(child_pointer("", 3), "/3");
}

TEST(Interval, OpenAndClosedEndsAreTheBoundaries) {
  const Interval half_open{0.0, 1.0, true, false};
  EXPECT_FALSE(half_open.contains(0.0));
  EXPECT_TRUE(half_open.contains(1e-300));
  EXPECT_TRUE(half_open.contains(1.0));
  EXPECT_FALSE(half_open.contains(std::nextafter(1.0, 2.0)));
  EXPECT_FALSE(half_open.contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(half_open.describe(), "in (0, 1]");
  EXPECT_EQ((Interval{0.0, std::numeric_limits<double>::infinity(), true, false}).describe(), "> 0");
  EXPECT_EQ((Interval{1.0}).describe(), ">= 1");
  EXPECT_EQ((Interval{}).describe(), "finite");
  EXPECT_FALSE(Interval{}.contains(std::numeric_limits<double>::infinity()));
}

TEST(NumberField, RangeOpenEndsAndRequiredAreNamedInTheReason) {
  const json j = {{"E", 1000.0}, {"nu", 0.5}, {"rho", "heavy"}, {"ok", 2e11}};
  FieldErrors errors;
  SpecObject m(j, "/materials/glass", errors);
  EXPECT_FALSE(m.number("E").range(1e3, 1e13).open_below().required().get());
  EXPECT_EQ(m.number("nu").range(-0.99, 0.5).or_default(0.3), 0.5);  // closed above: 0.5 allowed
  EXPECT_FALSE(m.number("nu").range(-0.99, 0.5).open_above().get());
  EXPECT_EQ(m.number("rho").at_least(1.0).or_default(7.0), 7.0);
  EXPECT_EQ(m.number("ok").range(1e3, 1e13).get(), 2e11);
  EXPECT_EQ(m.number("absent").range(0.0, 1.0).or_default(0.25), 0.25);  // optional: no error
  m.number("needed").range(0.0, 1.0).open_below().required().get();
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/materials/glass/E"), "must be in (1000, 1e+13], got 1000");
  EXPECT_EQ(r.at("/materials/glass/nu"), "must be in [-0.99, 0.5), got 0.5");
  EXPECT_EQ(r.at("/materials/glass/rho"), "must be a number >= 1");
  EXPECT_EQ(r.at("/materials/glass/needed"), "is required (a number in (0, 1])");
  EXPECT_EQ(r.size(), 4u);
}

TEST(NumberField, GetOrGivesTheFallbackOnlyWhenAbsent) {
  const json j = {{"ratio", 0.5}};
  FieldErrors errors;
  SpecObject g(j, "/grid", errors);
  EXPECT_EQ(g.number("absent").range(1.0, 10.0).get_or(1.5), 1.5);
  EXPECT_FALSE(g.number("ratio").range(1.0, 10.0).open_below().get_or(1.5));  // refused: no fallback
  EXPECT_FALSE(g.number("needed").required().get_or(1.5));
  EXPECT_EQ(g.text("form").one_of({"austin", "table"}).get_or("austin"), "austin");
  EXPECT_EQ(reasons(errors).size(), 2u);
}

TEST(IntegerField, RefusesFractionsAndValuesOutsideTheRange) {
  const json j = {{"a", 5}, {"b", 2.5}, {"c", 0}, {"d", 18446744073709551615ull}, {"e", 9223372036854775807ll}};
  FieldErrors errors;
  SpecObject o(j, "", errors);
  EXPECT_EQ(o.integer("a").range(1, 5).get(), 5);
  EXPECT_FALSE(o.integer("b").range(1, 5).get());
  EXPECT_EQ(o.integer("c").range(1, 100).or_default(7), 7);
  EXPECT_FALSE(o.integer("d").at_least(0).get());
  EXPECT_EQ(o.integer("e").at_least(0).get(), std::numeric_limits<std::int64_t>::max());
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/b"), "must be an integer in [1, 5]");
  EXPECT_EQ(r.at("/c"), "must be in [1, 100], got 0");
  EXPECT_EQ(r.at("/d"), "must be >= 0, got 18446744073709551615");
  EXPECT_EQ(r.size(), 3u);
}

TEST(TextField, ChoicesAreListedQuoted) {
  const json j = {{"type", "cubic"}, {"kind", 3}, {"name", "x"}};
  FieldErrors errors;
  SpecObject o(j, "/contact_model", errors);
  EXPECT_EQ(o.text("type").one_of({"hertz_mindlin", "linear_spring_dashpot"}).or_default("hertz_mindlin"), "hertz_mindlin");
  EXPECT_FALSE(o.text("kind").one_of({"local", "slurm"}).get());
  EXPECT_EQ(o.text("name").get(), "x");
  o.text("form").one_of({"a", "b"}).required().get();
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/contact_model/type"), "must be one of \"hertz_mindlin\", \"linear_spring_dashpot\", got \"cubic\"");
  EXPECT_EQ(r.at("/contact_model/kind"), "must be one of \"local\", \"slurm\"");
  EXPECT_EQ(r.at("/contact_model/form"), "is required (one of \"a\", \"b\")");
}

TEST(BoolField, OnlyTrueOrFalse) {
  const json j = {{"a", true}, {"b", 1}};
  FieldErrors errors;
  SpecObject o(j, "", errors);
  EXPECT_TRUE(o.boolean("a").or_default(false));
  EXPECT_FALSE(o.boolean("b").or_default(false));
  EXPECT_TRUE(o.boolean("c").or_default(true));
  EXPECT_EQ(reasons(errors).at("/b"), "must be true or false");
}

TEST(NumbersField, LengthAndEachElementAreChecked) {
  const json j = {{"size", {0.03, 0.03}}, {"short", {1.0}}, {"bad", {0.5, -1.0, "x"}}, {"scalar", 2.0}};
  FieldErrors errors;
  SpecObject o(j, "/bed", errors);
  EXPECT_EQ(o.numbers("size").range(1e-6, 100.0).size(2).get(), (std::vector<double>{0.03, 0.03}));
  EXPECT_FALSE(o.numbers("short").size(2, 5).get());
  EXPECT_FALSE(o.numbers("bad").range(0.0, 1.0).get());
  EXPECT_FALSE(o.numbers("scalar").size(3).get());
  o.numbers("m0").at_least(0.0).size(1, 4).required().get();
  o.numbers("fractions").range(0.0, 1.0).non_empty().required().get();
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/bed/short"), "must be an array of 2 to 5 numbers, got 1 entry");
  EXPECT_EQ(r.at("/bed/bad/1"), "must be in [0, 1], got -1");
  EXPECT_EQ(r.at("/bed/bad/2"), "must be a number in [0, 1]");
  EXPECT_FALSE(r.count("/bed/bad/0"));
  EXPECT_EQ(r.at("/bed/scalar"), "must be an array of 3 numbers");
  EXPECT_EQ(r.at("/bed/m0"), "is required (an array of 1 to 4 numbers >= 0)");
  EXPECT_EQ(r.at("/bed/fractions"), "is required (a non-empty array of numbers in [0, 1])");
}

TEST(SpecObject, FinishRefusesKeysNobodyReadAndListsTheKnownOnes) {
  const json j = {{"diameter", 0.01}, {"colour", "red"}, {"$schema", "x"}, {"a/b", 1}};
  FieldErrors errors;
  SpecObject o(j, "/ball", errors);
  o.number("diameter").range(1e-6, 1.0).get();
  o.has("speed");
  o.allow({"$schema"});
  o.finish();
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/ball/colour"), "unknown field (known: $schema, diameter, speed)");
  EXPECT_TRUE(r.count("/ball/a~1b"));
  EXPECT_EQ(r.size(), 2u);
}

TEST(SpecObject, AbsentIsSilentNotAnObjectIsReportedAndRequiredChildrenFollowTheirParent) {
  FieldErrors errors;
  const json j = {{"bed", 3}, {"ball", {{"speed", 1.0}}}};
  SpecObject root(j, "", errors);
  SpecObject bed = root.required_object("bed");
  EXPECT_FALSE(bed.valid());
  bed.number("mass").required().get();  // the bed reported itself: no second error for its field
  SpecObject end = root.object("end");
  EXPECT_FALSE(end.valid());
  EXPECT_EQ(end.number("max_time").or_default(0.05), 0.05);
  root.required_object("materials");
  SpecObject ball = root.required_object("ball");
  EXPECT_TRUE(ball.valid());
  EXPECT_EQ(ball.number("speed").range(0.0, 100.0).open_below().get(), 1.0);
  root.finish();
  ball.finish();
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/bed"), "must be an object");
  EXPECT_EQ(r.at("/materials"), "is required (an object)");
  EXPECT_EQ(r.size(), 2u);
  FieldErrors top;
  SpecObject not_object(json::array(), "", top);
  EXPECT_FALSE(not_object.valid());
  EXPECT_EQ(reasons(top).at(""), "must be an object");
}

TEST(FieldAt, ArrayElementsAreReadAtTheirPointer) {
  const json row = {0.1, 2.0};
  FieldErrors errors;
  EXPECT_EQ(number_at(row[0], "/bed/particles/0/0", errors).range(-100.0, 100.0).get(), 0.1);
  EXPECT_FALSE(number_at(row[1], "/bed/particles/0/1", errors).range(0.0, 1.0).open_below().get());
  EXPECT_FALSE(numbers_at(row, "/x", errors).size(3).get());
  const auto r = reasons(errors);
  EXPECT_EQ(r.at("/bed/particles/0/1"), "must be in (0, 1], got 2");
  EXPECT_EQ(r.at("/x"), "must be an array of 3 numbers, got 2 entries");
}

}  // namespace
}  // namespace millkin
