#include "dem/bed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include <hdf5.h>
#include <nlohmann/json.hpp>

#include "common/fnv1a64.hpp"
#include "common/hdf5_section.hpp"
#include "common/writer_private_path.hpp"
#include "dem/contact/contact_models.hpp"
#include "dem/simulation.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {

BedParticles load_bed_text(const std::string& path, std::size_t n_classes) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("bed file " + path + ": cannot be read");
  BedParticles b;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    double x, y, z, r;
    long c;
    if (!(s >> x >> y >> z >> r >> c))
      throw std::runtime_error("bed file " + path + " line " + std::to_string(lineno) + ": expected 'x y z radius class'");
    if (!(r > 0.0) || c < 0 || static_cast<std::size_t>(c) >= n_classes)
      throw std::runtime_error("bed file " + path + " line " + std::to_string(lineno) + ": radius must be > 0 and class in [0, " +
                               std::to_string(n_classes) + ")");
    b.x.push_back(x);
    b.y.push_back(y);
    b.z.push_back(z);
    b.radius.push_back(r);
    b.klass.push_back(static_cast<std::int32_t>(c));
  }
  return b;
}

void save_bed_text(const std::string& path, const BedParticles& b) {
  std::ofstream out(path);
  out << "# millkin bed: x y z radius class (SI)\n";
  out.precision(17);
  for (std::size_t i = 0; i < b.size(); ++i)
    out << b.x[i] << ' ' << b.y[i] << ' ' << b.z[i] << ' ' << b.radius[i] << ' ' << b.klass[i] << '\n';
}

namespace {
double particle_mass(double d, double rho) { return rho * std::numbers::pi / 6.0 * d * d * d; }
}  // namespace

std::vector<std::int64_t> class_counts(const Scene& s) {
  std::vector<std::int64_t> n;
  if (!s.classes.empty() && s.classes[0].count >= 0) {
    for (const auto& c : s.classes) n.push_back(c.count);
    return n;
  }
  double mass = s.bed.mass;
  if (mass <= 0.0) {
    // height given: bulk density at random close packing 0.6 of the mixture's solid density
    double inv_rho = 0.0;
    for (const auto& c : s.classes) inv_rho += c.mass_fraction / s.materials[static_cast<std::size_t>(c.material)].props.rho;
    mass = 0.6 / inv_rho * s.bed.Lx * s.bed.Ly * s.bed.height;
  }
  for (const auto& c : s.classes) {
    const double mp = particle_mass(c.diameter, s.materials[static_cast<std::size_t>(c.material)].props.rho);
    n.push_back(std::llround(mass * c.mass_fraction / mp));
  }
  return n;
}

BedEstimate estimate_bed(const Scene& s) {
  BedEstimate e;
  for (const auto n : class_counts(s)) e.particles += n;
  e.memory_bytes = kBytesPerParticle * static_cast<double>(e.particles);
  return e;
}

void check_bed_size(const Scene& s, FieldErrors& errors) {
  if (!s.bed.from_file.empty()) return;  // a stored bed is as large as its file
  const BedEstimate e = estimate_bed(s);
  if (e.particles <= kMaxParticles) return;
  char b[256];
  std::snprintf(b, sizeof b, "the bed would hold %lld particles (about %.1f GB of memory at %.0f bytes each); at most %lld",
                static_cast<long long>(e.particles), e.memory_bytes / 1e9, kBytesPerParticle,
                static_cast<long long>(kMaxParticles));
  errors.add("/bed", b);
}

BedParticles insert_random(const Scene& s, const JobContext& ctx) {
  FieldErrors too_large;
  check_bed_size(s, too_large);  // before the particle list is allocated, whoever calls
  too_large.throw_if_any();
  std::mt19937_64 rng(s.bed.seed);
  auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const auto counts = class_counts(s);
  struct Item {
    double r;
    std::int32_t c;
  };
  std::vector<Item> items;
  double volume = 0.0;
  for (std::size_t c = 0; c < counts.size(); ++c)
    for (std::int64_t k = 0; k < counts[c]; ++k) {
      const double spread = s.classes[c].spread * (2.0 * uniform() - 1.0);
      const double r = 0.5 * s.classes[c].diameter * (1.0 + spread);
      items.push_back({r, static_cast<std::int32_t>(c)});
      volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
  // Largest first: they are the hardest to place.
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.r > b.r; });
  const double Lx = s.bed.Lx, Ly = s.bed.Ly, r_max = items.empty() ? 0.0 : items.front().r;
  double H = volume / (s.bed.settle.insertion_solid_fraction * Lx * Ly) + 2.0 * r_max;
  const double cell = 2.0 * r_max;
  const int nx = std::max(1, static_cast<int>(Lx / cell)), ny = std::max(1, static_cast<int>(Ly / cell));
  const double cx = Lx / nx, cy = Ly / ny;
  std::vector<std::vector<std::int32_t>> grid;  // columns (ix, iy) then z layers, grown on demand
  auto layers = [&](double h) { return static_cast<int>(h / cell) + 2; };
  int nz = layers(H);
  grid.assign(static_cast<std::size_t>(nx * ny * nz), {});
  BedParticles b;
  auto cell_index = [&](int ix, int iy, int iz) { return (static_cast<std::size_t>(iz) * ny + iy) * nx + ix; };
  const bool periodic = s.bed.periodic;
  std::size_t n_placed = 0;
  for (const auto& it : items) {
    // Millions of placements take seconds: a cancel is honoured here too (a relaxed load each 1024).
    if ((++n_placed & 1023u) == 0) ctx.throw_if_cancelled();
    bool placed = false;
    for (int attempt = 0; !placed; ++attempt) {
      if (attempt > 0 && attempt % 500 == 0) {
        H *= 1.1;  // too crowded: give the insertion box more room
        const int nz2 = layers(H);
        std::vector<std::vector<std::int32_t>> g2(static_cast<std::size_t>(nx * ny * nz2));
        for (std::size_t k = 0; k < grid.size(); ++k) g2[k] = std::move(grid[k]);
        grid.swap(g2);
        nz = nz2;
      }
      const double lo_x = periodic ? 0.0 : it.r, hi_x = periodic ? Lx : Lx - it.r;
      const double lo_y = periodic ? 0.0 : it.r, hi_y = periodic ? Ly : Ly - it.r;
      const double x = lo_x + (hi_x - lo_x) * uniform();
      const double y = lo_y + (hi_y - lo_y) * uniform();
      const double z = it.r + (H - 2.0 * it.r) * uniform();
      const int ix = std::min(nx - 1, static_cast<int>(x / cx)), iy = std::min(ny - 1, static_cast<int>(y / cy));
      const int iz = std::min(nz - 1, static_cast<int>(z / cell));
      bool overlap = false;
      for (int dz = -1; dz <= 1 && !overlap; ++dz)
        for (int dy = -1; dy <= 1 && !overlap; ++dy)
          for (int dx = -1; dx <= 1 && !overlap; ++dx) {
            int jx = ix + dx, jy = iy + dy;
            const int jz = iz + dz;
            if (jz < 0 || jz >= nz) continue;
            if (periodic) jx = (jx + nx) % nx, jy = (jy + ny) % ny;
            else if (jx < 0 || jx >= nx || jy < 0 || jy >= ny) continue;
            for (const auto q : grid[cell_index(jx, jy, jz)]) {
              double ddx = x - b.x[q], ddy = y - b.y[q];
              if (periodic) ddx -= Lx * std::round(ddx / Lx), ddy -= Ly * std::round(ddy / Ly);
              const double ddz = z - b.z[q], rs = it.r + b.radius[q];
              if (ddx * ddx + ddy * ddy + ddz * ddz < rs * rs) {
                overlap = true;
                break;
              }
            }
          }
      if (overlap) continue;
      grid[cell_index(ix, iy, iz)].push_back(static_cast<std::int32_t>(b.size()));
      b.x.push_back(x);
      b.y.push_back(y);
      b.z.push_back(z);
      b.radius.push_back(it.r);
      b.klass.push_back(it.c);
      placed = true;
    }
  }
  return b;
}

Scene softened_scene(const Scene& s, double scale) {
  Scene soft = s;
  for (auto& m : soft.materials) m.props.E *= scale;
  soft.contact.linear.k_n *= scale;
  return soft;
}

namespace {

double total_mass(const Particles& p) {
  double m = 0.0;
  for (const double mi : p.mass) m += mi;
  return m;
}

double max_speed(const Particles& p) {
  double v2 = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) v2 = std::max(v2, p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return std::sqrt(v2);
}

// Steps `sim` in blocks until the rms speed is below rest_speed at a check after min_time (simulated, of
// this phase), or until time_limit. Returns whether it came to rest.
bool run_to_rest(Simulation& sim, double min_time, double time_limit, double rest_speed, double& rms_speed,
                 const JobContext& ctx) {
  const double mass = std::max(total_mass(sim.particles()), 1e-300);
  constexpr std::int64_t kCheckEvery = 200;
  while (true) {
    // Cancel is checked every step (one relaxed load): a block of a big bed takes seconds.
    for (std::int64_t k = 0; k < kCheckEvery; ++k) {
      sim.step();
      ctx.throw_if_cancelled();
    }
    rms_speed = std::sqrt(2.0 * sim.particle_kinetic_energy() / mass);
    if (sim.time() > min_time && rms_speed < rest_speed) return true;
    if (sim.time() >= time_limit) return false;
    ctx.report(std::min(1.0, sim.time() / time_limit), "settling the bed");
    ctx.throw_if_cancelled();
  }
}

// Positions wrapped into the periodic box, in the order of `order` (same particles).
BedParticles positions_of(const Particles& p, const Scene& scene, BedParticles order) {
  const double Lx = scene.bed.Lx, Ly = scene.bed.Ly;
  for (std::size_t i = 0; i < p.size(); ++i) {
    order.x[i] = scene.bed.periodic ? p.x[i] - Lx * std::floor(p.x[i] / Lx) : p.x[i];
    order.y[i] = scene.bed.periodic ? p.y[i] - Ly * std::floor(p.y[i] / Ly) : p.y[i];
    order.z[i] = p.z[i];
  }
  return order;
}

}  // namespace

SettleTimeSteps settle_time_steps(const Scene& scene, double dt, double top) {
  const SettleSpec& st = scene.bed.settle;
  SettleTimeSteps out;
  out.fall_speed = std::sqrt(2.0 * scene.gravity_magnitude() * std::max(top, scene.min_diameter()));
  const double fraction = dt / scene_time_step_limit(scene).limit;  // of the impact's limit
  Scene limits = scene;
  limits.time_step.contact_fraction *= st.contact_fraction_scale;
  out.relax = fraction * time_step_limit_at_speed(limits, out.fall_speed).limit;
  out.softened = st.stiffness_scale < 1.0
                     ? fraction * time_step_limit_at_speed(softened_scene(limits, st.stiffness_scale), out.fall_speed).limit
                     : out.relax;
  return out;
}

SettleResult settle_bed(const Scene& scene, BedParticles loose, double dt, const JobContext& ctx) {
  SettleResult out;
  const SettleSpec& st = scene.bed.settle;
  loose = spatially_sorted(loose, scene.min_diameter());
  const double fall_time = std::sqrt(2.0 * std::max(loose.top(), 1e-9) / scene.gravity_magnitude());  // nothing settles before this
  out.time_steps = settle_time_steps(scene, dt, loose.top());
  Ball none;
  const bool soften = st.stiffness_scale < 1.0;
  // Phase 1: fall and come to rest, softened if asked.
  const Scene first = soften ? softened_scene(scene, st.stiffness_scale) : scene;
  Simulation sim(make_simulation_config(first, out.time_steps.softened, false), make_particles(first, loose), none);
  out.at_rest = run_to_rest(sim, fall_time, st.max_time, st.rest_speed, out.rms_speed, ctx);
  out.simulated_time = sim.time();
  out.steps = sim.steps();
  Particles state = sim.particles();
  if (soften) {
    // Phase 2: the same packing at the scene's stiffness. The softened overlaps push the particles apart;
    // the contacts' damping takes that energy out. kRelaxSteps let the overlap excess spring out (a
    // gravity-loaded contact oscillates within ~50 steps) before the rest check can end the phase.
    out.soft_time = out.simulated_time;
    out.soft_steps = out.steps;
    constexpr std::int64_t kRelaxSteps = 2000;
    BedParticles packed = positions_of(state, scene, loose);
    Particles relaxed = make_particles(scene, packed);
    relaxed.vx = state.vx, relaxed.vy = state.vy, relaxed.vz = state.vz;
    relaxed.wx = state.wx, relaxed.wy = state.wy, relaxed.wz = state.wz;
    const double dt_relax = out.time_steps.relax;
    Simulation relax(make_simulation_config(scene, dt_relax, false), std::move(relaxed), none);
    const double limit = std::max(st.max_time - out.simulated_time, 2.0 * kRelaxSteps * dt_relax);
    const bool rested = run_to_rest(relax, kRelaxSteps * dt_relax, limit, st.rest_speed, out.rms_speed, ctx);
    out.at_rest = out.at_rest && rested;
    out.simulated_time += relax.time();
    out.steps += relax.steps();
    state = relax.particles();
  }
  out.max_speed = max_speed(state);
  out.bed = positions_of(state, scene, loose);
  return out;
}

PackingStatistics packing_statistics(const Scene& s, const BedParticles& b) {
  PackingStatistics out;
  const std::size_t n = b.size();
  out.particles = n;
  if (n == 0) return out;
  double z_sum = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    z_sum += b.z[i];
    volume += 4.0 / 3.0 * std::numbers::pi * b.radius[i] * b.radius[i] * b.radius[i];
    const double plate_overlap = b.radius[i] - b.z[i];
    if (plate_overlap > 0.0) ++out.plate_contacts, out.max_overlap = std::max(out.max_overlap, plate_overlap);
  }
  // A bed of uniform density between 0 and h has its centre of mass at h/2.
  out.height = 2.0 * z_sum / static_cast<double>(n);
  out.solid_fraction = volume / (s.bed.Lx * s.bed.Ly * out.height);
  std::size_t contacts = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = b.x[i] - b.x[j], dy = b.y[i] - b.y[j];
      if (s.bed.periodic) dx -= s.bed.Lx * std::round(dx / s.bed.Lx), dy -= s.bed.Ly * std::round(dy / s.bed.Ly);
      const double dz = b.z[i] - b.z[j], rs = b.radius[i] + b.radius[j];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 >= rs * rs) continue;
      ++contacts;
      out.max_overlap = std::max(out.max_overlap, rs - std::sqrt(d2));
    }
  out.coordination = 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
  return out;
}

std::string bed_definition(const Scene& s, double dt) {
  nlohmann::json d;
  auto material = [&](int m) {
    const auto& p = s.materials[static_cast<std::size_t>(m)].props;
    return nlohmann::json{{"E", p.E}, {"nu", p.nu}, {"rho", p.rho}};
  };
  std::vector<int> used;
  for (const auto& c : s.classes) {
    d["classes"].push_back({{"diameter", c.diameter}, {"spread", c.spread}, {"material", material(c.material)},
                            {"mass_fraction", c.mass_fraction}, {"count", c.count}});
    used.push_back(c.material);
  }
  used.push_back(s.bed.plate_material);
  if (!s.bed.periodic) used.push_back(s.bed.wall_material);
  for (const int a : used)
    for (const int b : used) {
      const auto& p = s.pair(a, b);
      d["pairs"].push_back({material(a), material(b), p.restitution, p.friction, p.rolling_friction});
    }
  d["plate"] = material(s.bed.plate_material);
  d["size"] = {s.bed.Lx, s.bed.Ly};
  d["periodic"] = s.bed.periodic;
  d["mass"] = s.bed.mass;
  d["height"] = s.bed.height;
  d["seed"] = s.bed.seed;
  d["model"] = kContactModels.name_of(s.contact.model);
  d["linear"] = {s.contact.linear.k_n, s.contact.linear.tangential_ratio};
  d["clip"] = s.contact.clip_normal_force;
  d["dt"] = dt;
  d["gravity"] = s.gravity;
  d["settle"] = {s.bed.settle.max_time, s.bed.settle.rest_speed, s.bed.settle.insertion_solid_fraction,
                 s.bed.settle.stiffness_scale, s.bed.settle.contact_fraction_scale};
  d["skin"] = s.skin_fraction;
  // 2: insertion density and softened settling + relaxation; 3: force sums fixed by the list; 4: the standard
  // FNV-1a offset basis in bed_hash (format 3 and older started one digit short of it), so no bed cached
  // under an old name is taken for one of the new ones; 5: settling at the step of the fall speed
  // (settle_time_steps), not the impact's dt.
  d["format"] = 5;
  return d.dump();
}

std::string bed_hash(const Scene& s, double dt) { return fnv1a64_hex(bed_definition(s, dt)); }

std::string data_dir() {
  if (const char* env = std::getenv("MILLKIN_DATA_DIR"); env && *env) return env;
  return "data";
}

std::string bed_cache_dir(const Scene& s) {
  if (!s.bed.cache_dir.empty()) return s.bed.cache_dir;
  return data_dir() + "/beds";
}

namespace {

struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Handle() {
    if (id >= 0) close(id);
  }
};

void write_dataset(hid_t file, const char* name, hid_t type, const void* data, hsize_t n) {
  H5Handle space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  H5Handle set{H5Dcreate2(file, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (set.id < 0 || (n > 0 && H5Dwrite(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
    throw std::runtime_error(std::string("HDF5: cannot write dataset ") + name);
}

void write_string_attribute(hid_t file, const char* name, const std::string& value) {
  H5Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, std::max<std::size_t>(1, value.size()));
  H5Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  H5Handle attr{H5Acreate2(file, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0 || H5Awrite(attr.id, type.id, value.c_str()) < 0)
    throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
}

bool read_string_attribute(hid_t file, const char* name, std::string& value) {
  if (H5Aexists(file, name) <= 0) return false;
  H5Handle attr{H5Aopen(file, name, H5P_DEFAULT), H5Aclose};
  H5Handle type{H5Aget_type(attr.id), H5Tclose};
  const std::size_t size = H5Tget_size(type.id);
  std::string buf(size, '\0');
  H5Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mem.id, size);
  if (H5Aread(attr.id, mem.id, buf.data()) < 0) return false;
  value = buf.substr(0, buf.find('\0'));
  return true;
}

template <class T>
bool read_dataset(hid_t file, const char* name, hid_t type, std::vector<T>& out) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return false;
  H5Handle set{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
  H5Handle space{H5Dget_space(set.id), H5Sclose};
  hsize_t n = 0;
  if (H5Sget_simple_extent_dims(space.id, &n, nullptr) != 1) return false;
  out.resize(n);
  return n == 0 || H5Dread(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0;
}

}  // namespace

namespace {
// The cache file as an error names it: relative to the data directory ("beds/bed-HASH.h5"), so that a job's
// message does not say where the server keeps its files; by its file name where it lies elsewhere.
std::string cache_name(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path inside =
      fs::absolute(path, ec).lexically_normal().lexically_relative(fs::absolute(data_dir(), ec).lexically_normal());
  if (!inside.empty() && *inside.begin() != "..") return inside.generic_string();
  return fs::path(path).filename().string();
}
}  // namespace

void save_bed_hdf5(const std::string& path, const BedParticles& b, const std::string& definition) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (ec) throw std::runtime_error("cannot store the settled bed " + cache_name(path) + ": its directory cannot be made (" + ec.message() + ")");
  // A name of this writer's own: Slurm array tasks (or workers) sharing a packing settle it at the same time,
  // and HDF5 refuses to create a file another process holds open.
  const std::string tmp = writer_private_path(path);
  {
    const Hdf5Section hdf5;
    H5Handle file{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw std::runtime_error("HDF5: cannot create the settled bed " + cache_name(path) + " (a temporary name of it)");
    const hsize_t n = b.size();
    write_dataset(file.id, "x", H5T_NATIVE_DOUBLE, b.x.data(), n);
    write_dataset(file.id, "y", H5T_NATIVE_DOUBLE, b.y.data(), n);
    write_dataset(file.id, "z", H5T_NATIVE_DOUBLE, b.z.data(), n);
    write_dataset(file.id, "radius", H5T_NATIVE_DOUBLE, b.radius.data(), n);
    write_dataset(file.id, "class", H5T_NATIVE_INT32, b.klass.data(), n);
    write_string_attribute(file.id, "definition", definition);
    write_string_attribute(file.id, "units", "m");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot store the settled bed " + cache_name(path) + ": " + ec.message());
}

bool load_bed_hdf5(const std::string& path, const std::string& definition, BedParticles& b) {
  if (!std::filesystem::exists(path)) return false;
  const Hdf5Section hdf5;
  H5E_auto2_t old_fn;
  void* old_data;
  H5Eget_auto2(H5E_DEFAULT, &old_fn, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  bool ok = false;
  {
    H5Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    std::string stored;
    ok = file.id >= 0 && read_string_attribute(file.id, "definition", stored) && stored == definition &&
         read_dataset(file.id, "x", H5T_NATIVE_DOUBLE, b.x) && read_dataset(file.id, "y", H5T_NATIVE_DOUBLE, b.y) &&
         read_dataset(file.id, "z", H5T_NATIVE_DOUBLE, b.z) &&
         read_dataset(file.id, "radius", H5T_NATIVE_DOUBLE, b.radius) &&
         read_dataset(file.id, "class", H5T_NATIVE_INT32, b.klass) && b.y.size() == b.x.size() &&
         b.z.size() == b.x.size() && b.radius.size() == b.x.size() && b.klass.size() == b.x.size();
  }
  H5Eset_auto2(H5E_DEFAULT, old_fn, old_data);
  return ok;
}

namespace {
// One lock per cache path, so that threads of this process wanting the same bed settle it once: the
// first settles and stores it, the others wait and then read it from the cache. Entries go when no one
// holds them.
std::shared_ptr<std::mutex> bed_lock(const std::string& path) {
  static std::mutex guard;
  static std::map<std::string, std::weak_ptr<std::mutex>> locks;
  std::lock_guard<std::mutex> hold(guard);
  std::erase_if(locks, [](const auto& entry) { return entry.second.expired(); });
  auto& slot = locks[path];
  auto lock = slot.lock();
  if (!lock) slot = lock = std::make_shared<std::mutex>();
  return lock;
}
}  // namespace

PreparedBed prepare_bed(const Scene& scene, double dt, const JobContext& ctx) {
  PreparedBed out;
  if (!scene.bed.from_file.empty()) {
    out.bed = load_bed_text(scene.bed.from_file, scene.classes.size());
    out.source = "file";
    out.path = scene.bed.from_file;
    return out;
  }
  if (!scene.bed.particles.empty()) {  // checked by parse_scene: finite, radius > 0, class in range
    for (const auto& p : scene.bed.particles) {
      out.bed.x.push_back(p[0]);
      out.bed.y.push_back(p[1]);
      out.bed.z.push_back(p[2]);
      out.bed.radius.push_back(p[3]);
      out.bed.klass.push_back(static_cast<std::int32_t>(p[4]));
    }
    out.source = "inline";
    return out;
  }
  const std::string definition = bed_definition(scene, dt);
  out.hash = bed_hash(scene, dt);
  out.path = bed_cache_dir(scene) + "/bed-" + out.hash + ".h5";
  std::shared_ptr<std::mutex> lock;
  std::unique_lock<std::mutex> settling;
  if (scene.bed.cache) {
    lock = bed_lock(out.path);
    settling = std::unique_lock<std::mutex>(*lock);
  }
  if (scene.bed.cache && load_bed_hdf5(out.path, definition, out.bed)) {
    out.source = "cache";
    return out;
  }
  SettleResult settled = settle_bed(scene, insert_random(scene, ctx), dt, ctx);
  out.bed = std::move(settled.bed);
  out.source = "prepared";
  out.at_rest = settled.at_rest;
  out.settle_time = settled.simulated_time;
  if (scene.bed.cache) save_bed_hdf5(out.path, out.bed, definition);
  else out.path.clear();
  return out;
}

}  // namespace millkin::dem
