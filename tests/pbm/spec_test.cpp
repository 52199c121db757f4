// The JSON spec: a valid spec parses; every invalid field is refused with its JSON pointer.
#include <tuple>

#include <gtest/gtest.h>

#include "common/validation.hpp"
#include "pbm/bounded_effectiveness.hpp"
#include "pbm/spec.hpp"

namespace millkin::pbm {
namespace {

using nlohmann::json;

json valid_spec() {
  return json::parse(R"({
    "grid": {"top_size": 2e-3, "ratio": 1.4142135623730951, "classes": 4},
    "breakage_rate": {"form": "austin", "A": 0.8, "alpha": 1.0, "mu": 3e-3, "Lambda": 3.0},
    "breakage_distribution": {"form": "austin", "phi": 0.6, "gamma": 1.0, "beta": 3.5},
    "effectiveness": {"form": "power_law", "kappa": 1.0, "omega": 1.0},
    "m0": [1, 0, 0, 0],
    "times": [0, 1, 2],
    "solver": {"rtol": 1e-8, "atol": 1e-12, "max_steps": 1000}
  })");
}

// The field errors of a spec's ValidationError ([] when it is valid).
std::vector<FieldError> field_errors(const json& spec) {
  try {
    parse_pbm_spec(spec);
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

// The pointers named ([] when the spec is valid).
std::vector<std::string> error_pointers(const json& spec) {
  std::vector<std::string> pointers;
  for (const auto& f : field_errors(spec)) pointers.push_back(f.pointer);
  return pointers;
}

TEST(PbmSpec, ValidSpecParses) {
  const PbmSpec s = parse_pbm_spec(valid_spec());
  EXPECT_EQ(s.problem.size(), 4u);
  EXPECT_FALSE(s.problem.is_linear());
  ASSERT_TRUE(s.austin_model.has_value());
  EXPECT_EQ(s.austin_model->kappa, 1.0);
  EXPECT_EQ(s.solver.max_steps, 1000);
}

struct BadField {
  std::string pointer;  // where the spec is changed, and the pointer the error must name
  json value;           // the bad value; null removes the field
};

TEST(PbmSpec, EveryInvalidFieldIsNamed) {
  const std::vector<BadField> cases = {
      {"/grid/top_size", -1.0},
      {"/grid/ratio", 0.9},
      {"/grid/classes", 1},
      {"/grid/classes", 1001},
      {"/grid/classes", 2.5},
      {"/grid/extra", 1},
      {"/breakage_rate/A", -0.1},
      {"/breakage_rate/alpha", 9.0},
      {"/breakage_rate/mu", 0.0},
      {"/breakage_rate/Lambda", 30.0},
      {"/breakage_rate/form", "weibull"},
      {"/breakage_distribution/phi", 1.5},
      {"/breakage_distribution/gamma", 0.0},
      {"/breakage_distribution/beta", "steep"},
      {"/breakage_distribution/delta", 9.0},
      {"/effectiveness/kappa", 4.5},
      {"/effectiveness/kappa", -4.5},
      {"/effectiveness/omega", -0.1},
      {"/effectiveness/omega", 3.1},
      {"/effectiveness/floor", 0.0},
      {"/effectiveness/colour", "blue"},
      {"/m0", json::array({0.5, 0.5, 0.5, 0.0})},
      {"/m0/2", -0.1},
      {"/m0", json::array({1.0, 0.0})},
      {"/times/1", -1.0},
      {"/times", json::array({0.0, 2.0, 1.0})},
      {"/solver/rtol", 1.0},
      {"/solver/atol", 0.0},
      {"/solver/max_steps", 0},
      {"/solver/method", "euler"},
      {"/solver/jacobian", "numeric"},
      {"/solver/positivity", "clip"},
      {"/colour", "blue"},
      {"/grid", nullptr},
      {"/times", nullptr},
      {"/m0", nullptr},
  };
  for (const auto& c : cases) {
    json spec = valid_spec();
    const json::json_pointer ptr(c.pointer);
    if (c.value.is_null()) spec.erase(ptr.back());  // only top-level removals are listed
    else if (ptr.back() == "2" && ptr.parent_pointer().back() == "m0") {
      spec["m0"] = json::array({0.9, 0.2, -0.1, 0.0});  // sums to 1, one entry negative
    } else {
      spec[ptr] = c.value;
    }
    std::string expected = c.pointer;
    if (c.pointer == "/times" && c.value.is_array()) expected = "/times/2";
    const auto pointers = error_pointers(spec);
    EXPECT_NE(std::find(pointers.begin(), pointers.end(), expected), pointers.end())
        << c.pointer << " = " << c.value.dump() << " was not reported; got " << ::testing::PrintToString(pointers);
  }
}

// The reason given for a pointer ("" when that pointer is not reported).
std::string reason_for(const json& spec, const std::string& pointer) {
  for (const auto& f : field_errors(spec))
    if (f.pointer == pointer) return f.reason;
  return "";
}

TEST(PbmSpec, SplitPowerLawParsesAndEveryBadFieldIsNamedWithItsLimit) {
  json spec = valid_spec();
  spec["effectiveness"] = {{"form", "split_power_law"}, {"kappa", 1.5}, {"omega_a", 0.5}, {"omega_d", 2.0}};
  const PbmSpec s = parse_pbm_spec(spec);
  EXPECT_EQ(s.effectiveness_form, EffectivenessForm::SplitPowerLaw);
  EXPECT_EQ(s.problem.F->name(), "split_power_law");
  EXPECT_FALSE(s.problem.is_linear());
  EXPECT_FALSE(s.austin_model.has_value());  // batch-milling fits take the power law (or none) only

  const std::vector<std::pair<std::string, json>> cases = {
      {"kappa", 4.5}, {"kappa", -4.5}, {"omega_a", -0.1}, {"omega_a", 3.1}, {"omega_d", -0.1}, {"omega_d", 3.1},
      {"floor", 0.0}, {"omega_d", nullptr}, {"omega_a", nullptr}, {"omega", 1.0}};
  for (const auto& [field, value] : cases) {
    json bad = spec;
    if (value.is_null()) bad["effectiveness"].erase(field);
    else bad["effectiveness"][field] = value;
    const std::string reason = reason_for(bad, "/effectiveness/" + field);
    EXPECT_FALSE(reason.empty()) << field << " = " << value.dump();
    if (field.rfind("omega_", 0) == 0 && !value.is_null()) {
      EXPECT_NE(reason.find("[0, 3]"), std::string::npos) << reason;
    }
    if (field == "kappa") {
      EXPECT_NE(reason.find("[-4, 4]"), std::string::npos) << reason;
    }
  }
}

TEST(PbmSpec, BoundsWrapTheFormAndEachBrokenLimitIsNamedByItsPointer) {
  json spec = valid_spec();
  spec["effectiveness"]["bounds"] = json::array({0.25, 4.0});
  const PbmSpec s = parse_pbm_spec(spec);
  const BoundedEffectiveness* bounded = as_bounded(s.problem.F.get());
  ASSERT_NE(bounded, nullptr);
  EXPECT_EQ(bounded->bounds().lo, 0.25);
  EXPECT_EQ(bounded->bounds().hi, 4.0);
  EXPECT_EQ(bounded->name(), "power_law");
  ASSERT_TRUE(s.effectiveness_bounds.has_value());
  ASSERT_TRUE(s.austin_model.has_value());  // a batch-milling fit keeps the bound
  ASSERT_TRUE(s.austin_model->bounds.has_value());
  EXPECT_NE(as_bounded(s.austin_model->problem().F.get()), nullptr);
  EXPECT_EQ(as_bounded(parse_pbm_spec(valid_spec()).problem.F.get()), nullptr);  // no bound unless asked

  const std::vector<std::tuple<json, std::string, std::string>> cases = {
      {json::array({0.0, 4.0}), "/effectiveness/bounds/0", "(0, 1]"},
      {json::array({1.2, 4.0}), "/effectiveness/bounds/0", "(0, 1]"},
      {json::array({0.5, 0.8}), "/effectiveness/bounds/1", "[1, 1000000]"},
      {json::array({0.5, 2e6}), "/effectiveness/bounds/1", "[1, 1000000]"},
      {json::array({0.5}), "/effectiveness/bounds", "0 < lo <= 1 <= hi <= 1000000"},
      {json("wide"), "/effectiveness/bounds", "0 < lo <= 1 <= hi <= 1000000"}};
  for (const auto& [value, pointer, limit] : cases) {
    json bad = valid_spec();
    bad["effectiveness"]["bounds"] = value;
    const std::string reason = reason_for(bad, pointer);
    EXPECT_NE(reason.find(limit), std::string::npos) << value.dump() << " at " << pointer << ": " << reason;
  }
  // Reported together with another bad field of the same form, and refused for form none.
  json two = valid_spec();
  two["effectiveness"]["kappa"] = 9.0;
  two["effectiveness"]["bounds"] = json::array({0.0, 4.0});
  const auto p = error_pointers(two);
  EXPECT_NE(std::find(p.begin(), p.end(), "/effectiveness/kappa"), p.end());
  EXPECT_NE(std::find(p.begin(), p.end(), "/effectiveness/bounds/0"), p.end());
  json none = valid_spec();
  none["effectiveness"] = {{"form", "none"}, {"bounds", json::array({0.5, 2.0})}};
  EXPECT_EQ(error_pointers(none), std::vector<std::string>{"/effectiveness/bounds"});
}

TEST(PbmSpec, BreakageMatrixColumnsAndDiagonalAreChecked) {
  json spec = valid_spec();
  spec["breakage_distribution"] = {{"form", "matrix"},
                                   {"b", json::array({json::array({0, 0, 0, 0}), json::array({0.5, 0, 0, 0}),
                                                      json::array({0.3, 0.6, 0, 0}), json::array({0.2, 0.4, 1.0, 0})})}};
  EXPECT_TRUE(error_pointers(spec).empty());
  spec["breakage_distribution"]["b"][3][0] = 0.2 + 1e-11;
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/breakage_distribution/b"});
  spec["breakage_distribution"]["b"][3][0] = 0.2;
  spec["breakage_distribution"]["b"][0][1] = 0.1;
  const auto p = error_pointers(spec);
  EXPECT_NE(std::find(p.begin(), p.end(), "/breakage_distribution/b/0/1"), p.end());
}

TEST(PbmSpec, RateTableSinkMustBeZeroAndExplicitSizesMustDecrease) {
  json spec = valid_spec();
  spec["breakage_rate"] = {{"form", "table"}, {"S", json::array({1.0, 0.5, 0.2, 0.1})}};
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/breakage_rate/S/3"});
  spec["breakage_rate"]["S"] = json::array({1.0, 0.5, 0.2});
  EXPECT_TRUE(error_pointers(spec).empty());
  spec["grid"] = {{"upper_sizes", json::array({2e-3, 1e-3, 1e-3, 2e-4})}};
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/grid/upper_sizes/2"});
}

TEST(PbmSpec, NearlyUnitMassIsRenormalisedAndSaidSo) {
  json spec = valid_spec();
  spec["m0"] = json::array({0.5, 0.5 + 5e-10, 0, 0});
  const PbmSpec s = parse_pbm_spec(spec);
  EXPECT_TRUE(s.problem.m0_renormalised);
  EXPECT_DOUBLE_EQ(s.problem.m0.sum(), 1.0);
  spec["m0"] = json::array({0.5, 0.5 + 2e-9, 0, 0});
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/m0"});
}

TEST(PbmSpec, FitSectionIsValidated) {
  json spec = valid_spec();
  spec["fit"] = {{"kind", "batch_milling"},
                 {"free", json::array({"A", "zeta"})},
                 {"data", {{"times", json::array({1.0, 2.0})}, {"m", json::array({json::array({0.5, 0.5, 0, 0})})}}}};
  const auto p = error_pointers(spec);
  EXPECT_NE(std::find(p.begin(), p.end(), "/fit/free/1"), p.end());
  EXPECT_NE(std::find(p.begin(), p.end(), "/fit/data/m"), p.end());
  spec["fit"] = {{"kind", "effectiveness"},
                 {"observations", json::array({{{"m", json::array({1, 0, 0, 0})}, {"class", 7}, {"F", 1.0}},
                                               {{"m", json::array({1, 0, 0, 0})}, {"class", 0}, {"F", 1.0}, {"sigma", 0}}})}};
  const auto q = error_pointers(spec);
  EXPECT_NE(std::find(q.begin(), q.end(), "/fit/observations/0/class"), q.end());
  EXPECT_NE(std::find(q.begin(), q.end(), "/fit/observations/1/sigma"), q.end());
}

// Shared parts of observations' errors: sources by name, numbered in order of first appearance; each point
// must keep an error of its own (the squares of its shared sigmas sum to less than sigma²).
TEST(PbmSpec, EffectivenessObservationsNameTheSourcesTheyShare) {
  json spec = valid_spec();
  auto obs = [](int cls, double sigma, json shared) {
    return json{{"m", json::array({0.5, 0, 0.5, 0})}, {"class", cls}, {"F", 1.0}, {"sigma", sigma}, {"shared", shared}};
  };
  spec["fit"] = {{"kind", "effectiveness"},
                 {"observations", json::array({obs(0, 0.2, json::array({{{"source", "mono 4 mm"}, {"sigma", 0.1}}})),
                                               obs(2, 0.2, json::array({{{"source", "mono 1 mm"}, {"sigma", 0.05}},
                                                                        {{"source", "mono 4 mm"}, {"sigma", 0.1}}})),
                                               obs(0, 0.3, json::array())})}};
  const PbmSpec s = parse_pbm_spec(spec);
  ASSERT_EQ(s.fit->observations.size(), 3u);
  const auto& o = s.fit->observations;
  ASSERT_EQ(o[0].shared.size(), 1u);
  EXPECT_EQ(o[0].shared[0].source, 0u);
  ASSERT_EQ(o[1].shared.size(), 2u);
  EXPECT_EQ(o[1].shared[0].source, 1u);
  EXPECT_EQ(o[1].shared[1].source, 0u);
  EXPECT_DOUBLE_EQ(o[1].shared[0].sigma, 0.05);
  EXPECT_TRUE(o[2].shared.empty());

  auto rejected = [&](json shared, double sigma) {
    json bad = spec;
    bad["fit"]["observations"][0] = obs(0, sigma, shared);
    return error_pointers(bad);
  };
  EXPECT_EQ(rejected(json::array({{{"source", "a"}, {"sigma", 0.2}}}), 0.2), std::vector<std::string>{"/fit/observations/0/shared"});
  EXPECT_EQ(rejected(json::array({{{"source", "a"}, {"sigma", 0.1}}, {{"source", "a"}, {"sigma", 0.1}}}), 0.3),
            std::vector<std::string>{"/fit/observations/0/shared/1/source"});
  EXPECT_EQ(rejected(json::array({{{"source", std::string(65, 'x')}, {"sigma", 0.1}}}), 0.3),
            std::vector<std::string>{"/fit/observations/0/shared/0/source"});
  EXPECT_EQ(rejected(json::array({{{"source", "a"}}}), 0.3), std::vector<std::string>{"/fit/observations/0/shared/0/sigma"});
  EXPECT_EQ(rejected(json::array({{{"source", "a"}, {"sigma", 0.1}, {"program", "x"}}}), 0.3),
            std::vector<std::string>{"/fit/observations/0/shared/0/program"});
  EXPECT_EQ(rejected(json{{"source", "a"}}, 0.3), std::vector<std::string>{"/fit/observations/0/shared"});
  // A bad sigma is named alone; its shared parts are still read (not refused as unknown).
  EXPECT_EQ(rejected(json::array({{{"source", "a"}, {"sigma", 0.1}}}), 0.0), std::vector<std::string>{"/fit/observations/0/sigma"});
}

// /fit/residual_scale: "F" (the default) or "ln_F", whose sigmas are SEs of ln F and whose F must be > 0.
TEST(PbmSpec, EffectivenessFitTakesItsResidualScale) {
  json spec = valid_spec();
  auto obs = [](double F) { return json{{"m", json::array({0.5, 0, 0.5, 0})}, {"class", 0}, {"F", F}, {"sigma", 0.1}}; };
  spec["fit"] = {{"kind", "effectiveness"}, {"observations", json::array({obs(0.8), obs(0.0)})}};
  EXPECT_EQ(parse_pbm_spec(spec).fit->residual_scale, ResidualScale::F);
  spec["fit"]["residual_scale"] = "F";
  EXPECT_EQ(parse_pbm_spec(spec).fit->residual_scale, ResidualScale::F);
  spec["fit"]["residual_scale"] = "ln_F";
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/fit/observations/1/F"});
  spec["fit"]["observations"][1]["F"] = 0.7;
  EXPECT_EQ(parse_pbm_spec(spec).fit->residual_scale, ResidualScale::LnF);
  spec["fit"]["residual_scale"] = "log";
  EXPECT_EQ(error_pointers(spec), std::vector<std::string>{"/fit/residual_scale"});
}

}  // namespace
}  // namespace millkin::pbm
