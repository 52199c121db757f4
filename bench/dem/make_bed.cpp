// dem-make-bed SCENE.json OUT.txt: prepares (or takes from the cache) the settled bed of a scene and
// writes it in the plain-text bed format ("x y z radius class"), e.g. for "bed": {"from_file": ...}.
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/time_step.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: dem-make-bed SCENE.json OUT.txt\n";
    return 2;
  }
  try {
    std::ifstream in(argv[1]);
    const auto scene = millkin::dem::parse_scene(nlohmann::json::parse(in));
    const double dt = millkin::dem::choose_time_step(scene, millkin::dem::scene_time_step_limit(scene));
    const auto bed = millkin::dem::prepare_bed(scene, dt, {});
    millkin::dem::save_bed_text(argv[2], bed.bed);
    std::cerr << bed.bed.size() << " particles (" << bed.source << ", settled " << (bed.at_rest ? "yes" : "no") << ") -> "
              << argv[2] << "\n";
  } catch (const millkin::ValidationError& e) {
    for (const auto& f : e.errors()) std::cerr << f.pointer << ": " << f.reason << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
