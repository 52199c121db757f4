#include <gtest/gtest.h>
#include <hdf5.h>

#include "harness.hpp"
#include "server/checksum.hpp"
#include "server/result_file.hpp"

namespace millkin::server::testing {
namespace {

std::string read_string_attribute(hid_t object, const char* name) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  H5Aread(a, t, s.data());
  H5Tclose(t);
  H5Aclose(a);
  return s;
}

TEST(ResultFile, WritesArraysWithUnitsAndProvenanceThroughARename) {
  TempDir dir;
  ProcessResult r;
  r.summary = {{"F", 0.42}};
  r.arrays = {{"pbm/mass_fraction", {2, 3}, {1, 2, 3, 4, 5, 6}, "1", "mass fraction per class"},
              {"t", {}, {0.0, 1.5}, "s", "output times"}};
  const auto path = dir.path() / "results" / "j.h5";
  write_result_file(path, r, {"j", "pbm", "9.9", "fnv1a64:00", R"({"a":1})"});
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_string_attribute(f, "engine_version"), "9.9");
  const hid_t d = H5Dopen2(f, "/pbm/mass_fraction", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t space = H5Dget_space(d);
  hsize_t dims[2];
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 2);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 2u);
  EXPECT_EQ(dims[1], 3u);
  std::vector<double> v(6);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  EXPECT_EQ(v, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(read_string_attribute(d, "units"), "1");
  EXPECT_EQ(read_string_attribute(d, "description"), "mass fraction per class");
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);

  EXPECT_EQ(describe_arrays(r).at(1).at("shape"), nlohmann::json::array({2}));
}

TEST(ResultFile, RefusesAShapeThatDoesNotMatchItsValues) {
  TempDir dir;
  ProcessResult r;
  r.arrays = {{"x", {4}, {1, 2}, "1", ""}};
  EXPECT_THROW(write_result_file(dir.path() / "x.h5", r, {}), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.h5"));
}

TEST(Checksum, Fnv1a64MatchesPublishedVectors) {
  // Test vectors of the FNV reference (Noll, "FNV hash" test suite): "" and "a".
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace millkin::server::testing
