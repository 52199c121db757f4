// Each model family's registry against api/schemas: every enum (or oneOf of fixed names) the family lists in
// its SchemaEnum array holds exactly the registry's names, and each parametric effectiveness form's branch
// of the pbm schema takes the keys and the kappa limits of its entry. A name added to a registry and not to
// the schema, or the other way, fails here.
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "breakage/collision_energy.hpp"
#include "breakage/energy_partition.hpp"
#include "dem/contact/contact_models.hpp"
#include "dem/contact/tangential_laws.hpp"
#include "dem/scene.hpp"
#include "pbm/effectiveness_forms.hpp"
#include "study/executor_kinds.hpp"
#include "study/study_spec.hpp"

namespace millkin {
namespace {

using nlohmann::json;

json schema(std::string_view file) {
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/api/schemas/" + std::string(file));
  EXPECT_TRUE(in) << file;
  return json::parse(in);
}

// The names the schema gives at one SchemaEnum.
std::set<std::string> schema_names(const SchemaEnum& where) {
  const json s = schema(where.schema);
  const json::json_pointer pointer{std::string(where.pointer)};
  if (!s.contains(pointer)) {
    ADD_FAILURE() << where.schema << " has nothing at " << where.pointer;
    return {};
  }
  std::set<std::string> names;
  for (const json& v : s.at(pointer)) {
    if (where.branch_key.empty()) names.insert(v.get<std::string>());
    else names.insert(v.at("properties").at(std::string(where.branch_key)).at("const").get<std::string>());
  }
  return names;
}

template <class Family>
std::set<std::string> registry_names(const Family& family) {
  const auto names = family.names();
  return {names.begin(), names.end()};
}

template <class Family, std::size_t N>
void expect_schema_holds(const Family& family, const std::array<SchemaEnum, N>& enums) {
  for (const SchemaEnum& where : enums)
    EXPECT_EQ(schema_names(where), registry_names(family)) << where.schema << " " << where.pointer;
}

TEST(RegistrySchema, ContactModelsAreTheDemImpactSchemasTypes) {
  expect_schema_holds(dem::kContactModels, dem::kContactModelSchemaEnums);
}

TEST(RegistrySchema, TangentialLawsAreTheDemImpactSchemasTangentialsAndTakeTheirParameters) {
  expect_schema_holds(dem::kTangentialLaws, dem::kTangentialLawSchemaEnums);
  const json contact = schema("dem-impact.schema.json").at(json::json_pointer("/properties/contact_model"));
  for (const auto& law : dem::kTangentialLaws) {
    if (law.parameter.empty()) continue;
    EXPECT_TRUE(contact.at("properties").contains(std::string(law.parameter))) << law.name << " " << law.parameter;
  }
}

// The schema's pairing (contact_model's allOf: if type is the model, tangential is its law) is the registry's.
TEST(RegistrySchema, EachContactModelComposesTheTangentialLawTheSchemaPairsItWith) {
  const json rules = schema("dem-impact.schema.json").at(json::json_pointer("/properties/contact_model/allOf"));
  std::set<std::string> paired;
  for (const auto& model : dem::kContactModels) {
    const json* rule = nullptr;
    for (const json& r : rules)
      if (r.at("if").at("properties").at("type").at("const") == model.name) rule = &r;
    ASSERT_NE(rule, nullptr) << model.name;
    EXPECT_EQ(rule->at("then").at("properties").at("tangential").at("const").get<std::string>(),
              dem::kTangentialLaws.name_of(model.tangential)) << model.name;
    paired.insert(std::string(model.name));
  }
  EXPECT_EQ(paired.size(), rules.size()) << "a pairing rule for a model the registry does not hold";
}

// Naming the tangential law is optional: a spec that names its model's law reads as one that does not (the
// specs written before the field existed), and another law is refused at its pointer, naming the one allowed.
TEST(Registry, TheTangentialLawDefaultsToTheModelsAndAnotherIsRefused) {
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/dem-impact-small.json");
  const json base = json::parse(in);
  for (const auto& model : dem::kContactModels) {
    json spec = base;
    spec["contact_model"] = {{"type", model.name}, {"stiffness", 1e5}};
    const dem::Scene without = dem::parse_scene(spec);
    spec["contact_model"]["tangential"] = dem::kTangentialLaws.name_of(model.tangential);
    EXPECT_TRUE(dem::parse_scene(spec) == without) << model.name;
    EXPECT_EQ(without.contact.model, model.key) << model.name;
    for (const auto& law : dem::kTangentialLaws) {
      if (law.key == model.tangential) continue;
      spec["contact_model"]["tangential"] = law.name;
      try {
        dem::parse_scene(spec);
        ADD_FAILURE() << model.name << " accepted tangential " << law.name;
      } catch (const ValidationError& e) {
        ASSERT_EQ(e.errors().size(), 1u) << e.what();
        EXPECT_EQ(e.errors()[0].pointer, "/contact_model/tangential");
        EXPECT_NE(e.errors()[0].reason.find(dem::kTangentialLaws.name_of(model.tangential)), std::string::npos)
            << e.errors()[0].reason;
      }
    }
  }
}

TEST(RegistrySchema, EnergyDefinitionsAndPartitionsAreTheSchemasEnums) {
  expect_schema_holds(breakage::kEnergyDefinitions, breakage::kEnergyDefinitionSchemaEnums);
  expect_schema_holds(breakage::kEnergyPartitions, breakage::kEnergyPartitionSchemaEnums);
}

TEST(RegistrySchema, ExecutorKindsAreTheStudySchemasKinds) {
  expect_schema_holds(study::kExecutorKinds, study::kExecutorKindSchemaEnums);
}

TEST(RegistrySchema, EffectivenessFormsAreThePbmSchemasBranchesAndTheStudysFitForms) {
  expect_schema_holds(pbm::kEffectivenessForms, pbm::kEffectivenessFormSchemaEnums);
  std::set<std::string> fittable{std::string(study::kFitEveryForm)};
  for (const auto form : pbm::fittable_forms()) fittable.insert(std::string(pbm::to_string(form)));
  EXPECT_EQ(schema_names({"study.schema.json", "/properties/fit/properties/form/enum", ""}), fittable);
}

// The schema fragment of each parametric form: its pbm branch requires kappa and the entry's exponent keys,
// with kappa's limits those the engine reads.
TEST(RegistrySchema, EachParametricFormsBranchTakesItsEntrysKeysAndKappaLimits) {
  const json branches = schema("pbm.schema.json").at(json::json_pointer("/properties/effectiveness/oneOf"));
  for (const auto& entry : pbm::kEffectivenessForms) {
    if (!entry.make) continue;
    const json* branch = nullptr;
    for (const json& b : branches)
      if (b.at("properties").at("form").at("const") == entry.name) branch = &b;
    ASSERT_NE(branch, nullptr) << entry.name;
    const json& props = branch->at("properties");
    std::set<std::string> required = branch->at("required");
    std::set<std::string> expected{"kappa", std::string(entry.omega)};
    if (!entry.omega_d.empty()) expected.insert(std::string(entry.omega_d));
    for (const auto& key : expected) {
      EXPECT_TRUE(props.contains(key)) << entry.name << " " << key;
      EXPECT_TRUE(required.count(key)) << entry.name << " requires " << key;
    }
    EXPECT_EQ(props.at("kappa").at("minimum").get<double>(), entry.kappa.lo) << entry.name;
    EXPECT_EQ(props.at("kappa").at("maximum").get<double>(), entry.kappa.hi) << entry.name;
    EXPECT_FALSE(entry.kappa.lo_open || entry.kappa.hi_open) << entry.name << ": the schema states closed limits";
  }
}

// F_i as a parametric branch's x-millkin-F describes it (pbm.schema.json's /effectiveness description), for
// the parameters p by key: what the web page (web/js/fit_forms.js) and bench/study/fit_forms_check.py compute.
double described_F(const json& d, const std::map<std::string, double>& p, const std::vector<double>& x,
                   const std::vector<double>& m, std::size_t i) {
  const bool finer_only = d.at("neighbours") == "finer";
  EXPECT_TRUE(finer_only || d.at("neighbours") == "all") << d;
  double s = 0.0;
  for (std::size_t q = finer_only ? i + 1 : 0; q < x.size(); ++q) {
    if (q == i) {
      s += m[q];
      continue;
    }
    const std::string& e = d.at(q < i ? "coarser_exponent" : "finer_exponent").get_ref<const std::string&>();
    s += std::pow(x[q] / x[i], p.at(e)) * m[q];
  }
  if (d.at("of_sum") == "power") return std::pow(s, p.at("kappa"));
  EXPECT_EQ(d.at("of_sum"), "saturating") << d;
  return 1.0 / (1.0 + p.at("kappa") * s);
}

// Each parametric form's x-millkin-F names its entry's exponent keys and gives the engine's F (the law
// make() builds) at compositions of 5 classes, for parameters across kappa's range: a client drawing F from
// the schema draws the engine's form.
TEST(RegistrySchema, EachParametricFormsDescribedFIsItsLaw) {
  const json branches = schema("pbm.schema.json").at(json::json_pointer("/properties/effectiveness/oneOf"));
  const std::vector<double> x{4e-3, 2.8e-3, 2e-3, 1.4e-3, 1e-3};
  const std::vector<std::vector<double>> compositions{
      {0.2, 0.2, 0.2, 0.2, 0.2}, {0.7, 0.0, 0.0, 0.0, 0.3}, {0.05, 0.1, 0.15, 0.3, 0.4}, {0.0, 0.0, 1.0, 0.0, 0.0}};
  int described = 0;
  for (const json& branch : branches) {
    const std::string name = branch.at("properties").at("form").at("const");
    const auto* entry = pbm::kEffectivenessForms.find(name);
    ASSERT_NE(entry, nullptr) << name;
    if (!branch.contains("x-millkin-F")) {
      EXPECT_EQ(entry->make, nullptr) << name << ": a parametric form without x-millkin-F";
      continue;
    }
    ASSERT_NE(entry->make, nullptr) << name << ": x-millkin-F on a form without a law";
    const json& d = branch.at("x-millkin-F");
    EXPECT_EQ(d.at("coarser_exponent"), entry->omega) << name;
    EXPECT_EQ(d.at("finer_exponent"), entry->omega_d.empty() ? entry->omega : entry->omega_d) << name;
    ++described;
    for (const double kappa : {entry->kappa.lo, 0.7, entry->kappa.hi}) {
      const pbm::FormParameters fp{kappa, 0.9, 1.6};
      const std::map<std::string, double> p{{"kappa", kappa}, {std::string(entry->omega), fp.omega},
                                            {entry->omega_d.empty() ? "unused" : std::string(entry->omega_d), fp.omega_d}};
      const auto law = entry->make(x, fp);
      for (const auto& m : compositions) {
        Eigen::VectorXd F(static_cast<Eigen::Index>(x.size()));
        law->evaluate(Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size())), F);
        for (std::size_t i = 0; i < x.size(); ++i) {
          const double want = F[static_cast<Eigen::Index>(i)];
          EXPECT_NEAR(described_F(d, p, x, m, i), want, 1e-12 * std::max(1.0, std::abs(want)))
              << name << " kappa " << kappa << " class " << i;
        }
      }
    }
  }
  EXPECT_EQ(described, static_cast<int>(pbm::fittable_forms().size())) << "every form a study fits is described";
}

// Every key of a family has its entry, once, and each law's own name (EffectivenessFactor::name) is its entry's.
TEST(Registry, EveryKeyHasOneEntryAndEachFormsLawCarriesItsName) {
  for (const auto& e : pbm::kEffectivenessForms) {
    EXPECT_EQ(&pbm::kEffectivenessForms.of(e.key), &e) << e.name;
    if (e.make) {
      EXPECT_EQ(e.make({2e-3, 1e-3}, {0.5, 1.0, 1.0})->name(), e.name);
    }
    EXPECT_EQ(e.make != nullptr, !e.omega.empty()) << e.name;
    EXPECT_EQ(e.fit != nullptr, e.free_parameters > 0) << e.name;
  }
  for (const auto& e : dem::kContactModels) EXPECT_EQ(&dem::kContactModels.of(e.key), &e) << e.name;
  for (const auto& e : dem::kTangentialLaws) EXPECT_EQ(&dem::kTangentialLaws.of(e.key), &e) << e.name;
  for (const auto& e : breakage::kEnergyDefinitions) EXPECT_EQ(&breakage::kEnergyDefinitions.of(e.key), &e) << e.name;
  for (const auto& e : breakage::kEnergyPartitions) EXPECT_EQ(&breakage::kEnergyPartitions.of(e.key), &e) << e.name;
  for (const auto& e : study::kExecutorKinds) EXPECT_EQ(&study::kExecutorKinds.of(e.key), &e) << e.name;
}

}  // namespace
}  // namespace millkin
