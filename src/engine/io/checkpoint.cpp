#include "soil_dem/io/checkpoint.h"

#include <hdf5.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "soil_dem/sim/simulation.h"
#include "h5.h"

namespace soil_dem::io {

namespace {

// Raised whenever the layout changes (2: the walls' radius, radial rate, displacement and load),
// so that an older checkpoint is refused by name instead of failing on a missing dataset.
constexpr const char* kFormat = "soil_dem checkpoint 3";

using h5::Id;

// The ledger's members by name; a member added to EnergyLedger without an entry here would be
// lost at a resume, which the size check catches at compile time.
const std::vector<std::pair<const char*, double EnergyLedger::*>>& ledger_fields() {
  static const std::vector<std::pair<const char*, double EnergyLedger::*>> fields = {
      {"contact_damping", &EnergyLedger::contact_damping},
      {"global_damping", &EnergyLedger::global_damping},
      {"friction", &EnergyLedger::friction},
      {"contact_work", &EnergyLedger::contact_work},
      {"wall_work", &EnergyLedger::wall_work},
      {"fracture_reference", &EnergyLedger::fracture_reference},
      {"guard_energy", &EnergyLedger::guard_energy},
      {"guard_wall_work", &EnergyLedger::guard_wall_work},
      {"last_kinetic", &EnergyLedger::last_kinetic},
      {"cohesion_budget", &EnergyLedger::cohesion_budget},
      {"growth_energy", &EnergyLedger::growth_energy},
      {"growth_work", &EnergyLedger::growth_work},
      {"sleep", &EnergyLedger::sleep}};
  return fields;
}
static_assert(sizeof(EnergyLedger) == 13 * sizeof(double), "a new EnergyLedger member needs its checkpoint entry");

template <class T>
void ints(const h5::File& f, hid_t g, const char* name, const std::vector<T>& v, hid_t ftype, hid_t mtype,
          const char* units) {
  f.dataset(g, name, ftype, mtype, v.size(), 0, v.data(), units);
}

void vec3(const h5::File& f, hid_t g, const char* name, const Vec3& v, const char* units) {
  f.doubles(g, name, std::vector<double>{v.x(), v.y(), v.z()}, 0, units);
}

Vec3 read_vec3(const h5::File& f, hid_t g, const char* name) {
  const std::vector<double> v = f.read_doubles(g, name);
  if (v.size() != 3) f.fail(std::string("dataset '") + name + "' has " + std::to_string(v.size()) + " values, not 3");
  return {v[0], v[1], v[2]};
}

long long read_ll(const h5::File& f, hid_t g, const char* name) {
  long long v = 0;
  f.read_attr(g, name, H5T_NATIVE_LLONG, &v);
  return v;
}

double read_double(const h5::File& f, hid_t g, const char* name) {
  double v = 0;
  f.read_attr(g, name, H5T_NATIVE_DOUBLE, &v);
  return v;
}

void write_run(const h5::File& f, hid_t root, const RunRecord& r) {
  Id g = f.create_group(root, "checkpoint/run");
  f.attr(g, "time_s", r.time);
  f.attr(g, "steps", static_cast<long long>(r.steps));
  f.attr(g, "removed", static_cast<long long>(r.removed));
  f.attr(g, "removed_clumps", static_cast<long long>(r.removed_clumps));
  f.attr(g, "neighbor_builds", static_cast<long long>(r.neighbor_builds));
  f.attr(g, "force_rebuild", r.force_rebuild ? 1LL : 0LL);
  std::vector<std::string> names;
  std::vector<double> ledger;
  for (const auto& [name, member] : ledger_fields()) {
    names.emplace_back(name);
    ledger.push_back(r.ledger.*member);
  }
  f.doubles(g, "ledger", ledger, 0, "J");
  f.attr(g, "ledger_names", names);
  std::vector<std::string> walls;
  std::vector<Vec3> point, normal, velocity, force, displacement, spin, torque;
  std::vector<double> work, rotation, radius, radial_velocity, radial_displacement, radial_load;
  for (const WallRecord& w : r.walls) {
    radius.push_back(w.radius);
    radial_velocity.push_back(w.radial_velocity);
    radial_displacement.push_back(w.radial_displacement);
    radial_load.push_back(w.radial_load);
    spin.push_back(w.angular_velocity);
    torque.push_back(w.torque);
    rotation.push_back(w.rotation);
    walls.push_back(w.name);
    point.push_back(w.point);
    normal.push_back(w.normal);
    velocity.push_back(w.velocity);
    force.push_back(w.force);
    displacement.push_back(w.displacement);
    work.push_back(w.work);
  }
  f.attr(g, "wall_count", static_cast<long long>(walls.size()));
  if (!walls.empty()) f.attr(g, "wall_names", walls);
  f.vec3s(g, "wall_point", point, "m");
  f.vec3s(g, "wall_normal", normal, "1 (unit vector)");
  f.vec3s(g, "wall_velocity", velocity, "m/s");
  f.vec3s(g, "wall_force", force, "N");
  f.vec3s(g, "wall_displacement", displacement, "m");
  f.doubles(g, "wall_work", work, 0, "J");
  f.vec3s(g, "wall_angular_velocity", spin, "rad/s");
  f.vec3s(g, "wall_torque", torque, "N m");
  f.doubles(g, "wall_rotation", rotation, 0, "rad");
  f.doubles(g, "wall_radius", radius, 0, "m");
  f.doubles(g, "wall_radial_velocity", radial_velocity, 0, "m/s");
  f.doubles(g, "wall_radial_displacement", radial_displacement, 0, "m");
  f.doubles(g, "wall_radial_load", radial_load, 0, "N");

  for (std::size_t k = 0; k < r.tools.size(); ++k) {
    const ToolRecord& t = r.tools[k];
    Id tg = f.create_group(root, "checkpoint/tools/" + std::to_string(k));
    f.attr(tg, "name", t.name);
    const Eigen::Matrix4d& m = t.state.T_world_body.matrix();
    f.doubles(tg, "pose", std::vector<double>(m.data(), m.data() + 16), 0, "m (translation), 1 (rotation)");
    vec3(f, tg, "velocity", t.state.v_world, "m/s");
    vec3(f, tg, "angular_velocity", t.state.w_world, "rad/s");
    vec3(f, tg, "force", t.force, "N");
    vec3(f, tg, "torque", t.torque, "N m");
    f.attr(tg, "work", t.work);
    f.attr(tg, "displacement_bound", t.displacement_bound);
    f.attr(tg, "surface_elapsed", t.surface_load.elapsed);
    f.attr(tg, "units", "work: J, displacement_bound: m, surface_elapsed: s");
    std::vector<std::uint32_t> particle, triangle;
    std::vector<std::uint8_t> feature, sliding;
    std::vector<Vec3> point_body, point_world, contact_force;
    std::vector<double> overlap;
    for (const ToolContact& c : t.contacts) {
      particle.push_back(c.particle);
      triangle.push_back(c.triangle);
      feature.push_back(static_cast<std::uint8_t>(c.feature));
      sliding.push_back(c.sliding ? 1 : 0);
      point_body.push_back(c.point_body);
      point_world.push_back(c.point_world);
      contact_force.push_back(c.force_world);
      overlap.push_back(c.overlap);
    }
    ints(f, tg, "contact_particle", particle, H5T_STD_U32LE, H5T_NATIVE_UINT32, "1 (particle index)");
    ints(f, tg, "contact_triangle", triangle, H5T_STD_U32LE, H5T_NATIVE_UINT32, "1 (triangle index)");
    ints(f, tg, "contact_feature", feature, H5T_STD_U8LE, H5T_NATIVE_UINT8, "1 (MeshFeature, tool/tool_body.h)");
    ints(f, tg, "contact_sliding", sliding, H5T_STD_U8LE, H5T_NATIVE_UINT8, "1 (0/1)");
    f.vec3s(tg, "contact_point_body", point_body, "m");
    f.vec3s(tg, "contact_point_world", point_world, "m");
    f.vec3s(tg, "contact_force", contact_force, "N");
    f.doubles(tg, "contact_overlap", overlap, 0, "m");
    f.doubles(tg, "contact_history", t.contact_history, 0, "m (history_stride per contact)");
    f.doubles(tg, "surface_normal_impulse", t.surface_load.normal_impulse, 0, "N s");
    f.doubles(tg, "surface_tangential_impulse", t.surface_load.tangential_impulse, 0, "N s");
    f.doubles(tg, "surface_friction_work", t.surface_load.friction_work, 0, "J");
    f.doubles(tg, "surface_time_at_limit", t.surface_load.time_at_limit, 0, "s");
    ints(f, tg, "candidates", t.candidates, H5T_STD_U32LE, H5T_NATIVE_UINT32, "1 (particle index)");
    ints(f, tg, "candidate_triangle_start", t.candidate_triangle_start, H5T_STD_U32LE, H5T_NATIVE_UINT32,
         "1 (offset into candidate_triangles)");
    ints(f, tg, "candidate_triangles", t.candidate_triangles, H5T_STD_U32LE, H5T_NATIVE_UINT32,
         "1 (triangle index)");
  }
  f.attr(g, "tool_count", static_cast<long long>(r.tools.size()));
  ints(f, g, "sleep_asleep", r.sleep.asleep, H5T_STD_U32LE, H5T_NATIVE_UINT32, "1 (particle index)");
  f.doubles(g, "sleep_rest", std::vector<double>(r.sleep.rest.begin(), r.sleep.rest.end()), 0, "s");
  f.vec3s(g, "sleep_balance_ref", r.sleep.balance_ref, "N");
  f.attr(g, "sleep_sleeps", static_cast<long long>(r.sleep.sleeps));
  f.attr(g, "sleep_wakes", static_cast<long long>(r.sleep.wakes));
  f.attr(g, "sleep_steps", static_cast<long long>(r.sleep.steps));
  f.attr(g, "sleep_asleep_steps", r.sleep.asleep_steps);
}

RunRecord read_run(const h5::File& f, hid_t root) {
  RunRecord r;
  Id g = f.open_group(root, "checkpoint/run");
  r.time = read_double(f, g, "time_s");
  r.steps = static_cast<long>(read_ll(f, g, "steps"));
  r.removed = static_cast<long>(read_ll(f, g, "removed"));
  r.removed_clumps = static_cast<long>(read_ll(f, g, "removed_clumps"));
  r.neighbor_builds = static_cast<long>(read_ll(f, g, "neighbor_builds"));
  r.force_rebuild = read_ll(f, g, "force_rebuild") != 0;
  const std::vector<std::string> names = f.read_strings(g, "ledger_names");
  const std::vector<double> ledger = f.read_doubles(g, "ledger");
  const auto& fields = ledger_fields();
  if (names.size() != fields.size() || ledger.size() != fields.size())
    f.fail("checkpoint/run: the ledger has " + std::to_string(ledger.size()) + " terms, this version " +
           std::to_string(fields.size()));
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (names[k] != fields[k].first)
      f.fail("checkpoint/run: ledger term " + std::to_string(k) + " is '" + names[k] + "', expected '" +
             fields[k].first + "'");
    r.ledger.*fields[k].second = ledger[k];
  }
  const auto walls = static_cast<std::size_t>(read_ll(f, g, "wall_count"));
  const std::vector<std::string> wall_names = walls ? f.read_strings(g, "wall_names") : std::vector<std::string>{};
  const auto point = f.read_vec3s(g, "wall_point"), normal = f.read_vec3s(g, "wall_normal"),
             velocity = f.read_vec3s(g, "wall_velocity"), force = f.read_vec3s(g, "wall_force"),
             displacement = f.read_vec3s(g, "wall_displacement");
  const std::vector<double> work = f.read_doubles(g, "wall_work");
  const auto spin = f.read_vec3s(g, "wall_angular_velocity"), torque = f.read_vec3s(g, "wall_torque");
  const std::vector<double> rotation = f.read_doubles(g, "wall_rotation");
  const std::vector<double> radius = f.read_doubles(g, "wall_radius"),
                            radial_velocity = f.read_doubles(g, "wall_radial_velocity"),
                            radial_displacement = f.read_doubles(g, "wall_radial_displacement"),
                            radial_load = f.read_doubles(g, "wall_radial_load");
  for (const std::size_t size : {wall_names.size(), point.size(), normal.size(), velocity.size(), force.size(),
                                 displacement.size(), work.size(), spin.size(), torque.size(), rotation.size(),
                                 radius.size(), radial_velocity.size(), radial_displacement.size(), radial_load.size()})
    if (size != walls) f.fail("checkpoint/run: the wall datasets do not all have wall_count rows");
  for (std::size_t w = 0; w < walls; ++w)
    r.walls.push_back({wall_names[w], point[w], normal[w], velocity[w], force[w], displacement[w], work[w], spin[w],
                       rotation[w], torque[w], radius[w], radial_velocity[w], radial_displacement[w], radial_load[w]});

  const auto tools = static_cast<std::size_t>(read_ll(f, g, "tool_count"));
  for (std::size_t k = 0; k < tools; ++k) {
    const std::string at = "checkpoint/tools/" + std::to_string(k);
    Id tg = f.open_group(root, at);
    ToolRecord t;
    t.name = f.read_string(tg, "name");
    const std::vector<double> pose = f.read_doubles(tg, "pose");
    if (pose.size() != 16) f.fail(at + "/pose: " + std::to_string(pose.size()) + " values, not 16");
    t.state.T_world_body.matrix() = Eigen::Map<const Eigen::Matrix4d>(pose.data());
    t.state.v_world = read_vec3(f, tg, "velocity");
    t.state.w_world = read_vec3(f, tg, "angular_velocity");
    t.force = read_vec3(f, tg, "force");
    t.torque = read_vec3(f, tg, "torque");
    t.work = read_double(f, tg, "work");
    t.displacement_bound = read_double(f, tg, "displacement_bound");
    t.surface_load.elapsed = read_double(f, tg, "surface_elapsed");
    const auto particle = f.read_ints<std::uint32_t>(tg, "contact_particle", H5T_NATIVE_UINT32);
    const auto triangle = f.read_ints<std::uint32_t>(tg, "contact_triangle", H5T_NATIVE_UINT32);
    const auto feature = f.read_ints<std::uint8_t>(tg, "contact_feature", H5T_NATIVE_UINT8);
    const auto sliding = f.read_ints<std::uint8_t>(tg, "contact_sliding", H5T_NATIVE_UINT8);
    const auto point_body = f.read_vec3s(tg, "contact_point_body");
    const auto point_world = f.read_vec3s(tg, "contact_point_world");
    const auto contact_force = f.read_vec3s(tg, "contact_force");
    const auto overlap = f.read_doubles(tg, "contact_overlap");
    const std::size_t nc = particle.size();
    for (const std::size_t size : {triangle.size(), feature.size(), sliding.size(), point_body.size(),
                                   point_world.size(), contact_force.size(), overlap.size()})
      if (size != nc) f.fail(at + ": the contact datasets do not all have the same rows");
    for (std::size_t c = 0; c < nc; ++c) {
      if (feature[c] > static_cast<std::uint8_t>(MeshFeature::vertex_c)) f.fail(at + "/contact_feature: bad value");
      ToolContact tc;
      tc.particle = particle[c];
      tc.triangle = triangle[c];
      tc.feature = static_cast<MeshFeature>(feature[c]);
      tc.point_body = point_body[c];
      tc.point_world = point_world[c];
      tc.force_world = contact_force[c];
      tc.overlap = overlap[c];
      tc.sliding = sliding[c] != 0;
      t.contacts.push_back(tc);
    }
    t.contact_history = f.read_doubles(tg, "contact_history");
    t.surface_load.normal_impulse = f.read_doubles(tg, "surface_normal_impulse");
    t.surface_load.tangential_impulse = f.read_doubles(tg, "surface_tangential_impulse");
    t.surface_load.friction_work = f.read_doubles(tg, "surface_friction_work");
    t.surface_load.time_at_limit = f.read_doubles(tg, "surface_time_at_limit");
    t.candidates = f.read_ints<std::uint32_t>(tg, "candidates", H5T_NATIVE_UINT32);
    t.candidate_triangle_start = f.read_ints<std::uint32_t>(tg, "candidate_triangle_start", H5T_NATIVE_UINT32);
    t.candidate_triangles = f.read_ints<std::uint32_t>(tg, "candidate_triangles", H5T_NATIVE_UINT32);
    r.tools.push_back(std::move(t));
  }
  r.sleep.asleep = f.read_ints<std::uint32_t>(g, "sleep_asleep", H5T_NATIVE_UINT32);
  const std::vector<double> rest = f.read_doubles(g, "sleep_rest");
  r.sleep.rest.assign(rest.begin(), rest.end());  // written from floats: exact
  r.sleep.balance_ref = f.read_vec3s(g, "sleep_balance_ref");
  r.sleep.sleeps = static_cast<long>(read_ll(f, g, "sleep_sleeps"));
  r.sleep.wakes = static_cast<long>(read_ll(f, g, "sleep_wakes"));
  r.sleep.steps = static_cast<long>(read_ll(f, g, "sleep_steps"));
  r.sleep.asleep_steps = read_double(f, g, "sleep_asleep_steps");
  return r;
}

void write_outputs(const h5::File& f, hid_t root, const OutputSet::ResumePoint& p) {
  Id g = f.create_group(root, "checkpoint/outputs");
  f.attr(g, "timeseries_bytes", p.timeseries_bytes);
  f.attr(g, "traces_bytes", p.traces_bytes);
  f.attr(g, "timeseries_rows", static_cast<long long>(p.timeseries_rows));
  f.attr(g, "traces_rows", static_cast<long long>(p.traces_rows));
  f.attr(g, "frames", static_cast<long long>(p.frames));
  f.attr(g, "tool_series_rows", static_cast<long long>(p.tool_series_rows));
  const std::vector<std::int64_t> next(p.next_k.begin(), p.next_k.end()), last(p.last_step.begin(), p.last_step.end());
  ints(f, g, "next_k", next, H5T_STD_I64LE, H5T_NATIVE_INT64, "1 (timeseries, traces, frames, tool series, checkpoint)");
  ints(f, g, "last_step", last, H5T_STD_I64LE, H5T_NATIVE_INT64, "1 (the same order)");
  f.attr(g, "fed_step", static_cast<long long>(p.fed_step));
  f.attr(g, "fed_time_s", p.fed_time);
  f.attr(g, "units", "bytes, rows, frames, steps: counts; fed_time_s: s");
}

OutputSet::ResumePoint read_outputs(const h5::File& f, hid_t root) {
  OutputSet::ResumePoint p;
  Id g = f.open_group(root, "checkpoint/outputs");
  p.timeseries_bytes = read_ll(f, g, "timeseries_bytes");
  p.traces_bytes = read_ll(f, g, "traces_bytes");
  p.timeseries_rows = static_cast<long>(read_ll(f, g, "timeseries_rows"));
  p.traces_rows = static_cast<long>(read_ll(f, g, "traces_rows"));
  p.frames = static_cast<long>(read_ll(f, g, "frames"));
  p.tool_series_rows = static_cast<long>(read_ll(f, g, "tool_series_rows"));
  const auto next = f.read_ints<std::int64_t>(g, "next_k", H5T_NATIVE_INT64);
  const auto last = f.read_ints<std::int64_t>(g, "last_step", H5T_NATIVE_INT64);
  if (next.size() != p.next_k.size() || last.size() != p.last_step.size())
    f.fail("checkpoint/outputs: the schedule has " + std::to_string(next.size()) + " slots, this version " +
           std::to_string(p.next_k.size()));
  for (std::size_t k = 0; k < p.next_k.size(); ++k) {
    p.next_k[k] = static_cast<long>(next[k]);
    p.last_step[k] = static_cast<long>(last[k]);
  }
  p.fed_step = static_cast<long>(read_ll(f, g, "fed_step"));
  p.fed_time = read_double(f, g, "fed_time_s");
  return p;
}

}  // namespace

std::uint64_t file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read: " + std::strerror(errno));
  std::uint64_t h = 1469598103934665603ULL;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize k = 0; k < in.gcount(); ++k) {
      h ^= static_cast<unsigned char>(buf[k]);
      h *= 1099511628211ULL;
    }
  }
  return h;
}

void write_checkpoint(const std::string& path, const Simulation& sim, const CheckpointOrigin& origin,
                      const OutputSet::ResumePoint& outputs, const std::vector<metrics::DigMetrics>& dig) {
  const std::string part = path + ".part";
  sim.save_bed(part);
  {
    h5::File f(part, "checkpoint");
    Id file = f.open_write();
    f.attr(file, "checkpoint_format", kFormat);
    write_run(f, file, sim.run_record());
    write_outputs(f, file, outputs);
    Id dg = f.create_group(file, "checkpoint/dig");
    f.attr(dg, "tool_count", static_cast<long long>(dig.size()));
    for (std::size_t k = 0; k < dig.size(); ++k) {
      std::vector<std::string> names;
      std::vector<double> values;
      for (const auto& [name, value] : dig[k].running_sums()) {
        names.push_back(name);
        values.push_back(value);
      }
      const std::string key = "tool_" + std::to_string(k);
      f.doubles(dg, key, values, 0, "see tool_K_names (the unit ends each name)");
      f.attr(dg, key + "_names", names);
    }
    Id sg = f.create_group(file, "checkpoint/scene");
    f.attr(sg, "source", origin.scene_source);
    f.attr(sg, "hash", H5T_STD_U64LE, H5T_NATIVE_UINT64, &origin.scene_hash);
    f.attr(sg, "override_count", static_cast<long long>(origin.overrides.size()));
    if (!origin.overrides.empty()) f.attr(sg, "overrides", origin.overrides);
    f.attr(sg, "threads", static_cast<long long>(origin.threads));
    f.ok(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
    f.ok(file.close(), "H5Fclose");
  }
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec) throw Error(path + ": cannot replace the checkpoint with " + part + ": " + ec.message());
}

Checkpoint read_checkpoint(const std::string& path) {
  h5::File f(path, "checkpoint");
  {
    std::FILE* probe = std::fopen(path.c_str(), "rb");
    if (!probe) f.fail(std::string("cannot open the checkpoint: ") + std::strerror(errno));
    std::fclose(probe);
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    h5::last_error();
    f.fail("not a checkpoint (not HDF5)");
  }
  Id file = f.open_read();
  if (f.has_attr(file, "checkpoint_format") && f.read_string(file, "checkpoint_format") != kFormat)
    f.fail("written as '" + f.read_string(file, "checkpoint_format") + "', and this soil_dem resumes only '" +
           kFormat + "': start the run afresh (the file is still a bed for particles.from_file)");
  if (!f.has_attr(file, "checkpoint_format"))
    f.fail(std::string("not a checkpoint: no checkpoint_format '") + kFormat +
           "' (a bed saved with --save-bed starts a run with particles.from_file, it does not resume one)");
  Checkpoint c;
  c.dt = read_double(f, file, "dt_s");
  c.run = read_run(f, file);
  c.outputs = read_outputs(f, file);
  Id dg = f.open_group(file, "checkpoint/dig");
  const auto tools = static_cast<std::size_t>(read_ll(f, dg, "tool_count"));
  for (std::size_t k = 0; k < tools; ++k) {
    const std::string key = "tool_" + std::to_string(k);
    const std::vector<double> values = f.read_doubles(dg, key);
    const std::vector<std::string> names = f.read_strings(dg, key + "_names");
    if (names.size() != values.size()) f.fail("checkpoint/dig/" + key + ": names and values differ in count");
    std::vector<std::pair<std::string, double>> sums;
    for (std::size_t q = 0; q < values.size(); ++q) sums.emplace_back(names[q], values[q]);
    c.dig.push_back(std::move(sums));
  }
  Id sg = f.open_group(file, "checkpoint/scene");
  c.origin.scene_source = f.read_string(sg, "source");
  f.read_attr(sg, "hash", H5T_NATIVE_UINT64, &c.origin.scene_hash);
  if (read_ll(f, sg, "override_count") > 0) c.origin.overrides = f.read_strings(sg, "overrides");
  c.origin.threads = static_cast<int>(read_ll(f, sg, "threads"));
  return c;
}

}  // namespace soil_dem::io
