#include "soil_dem/io/bed_file.h"

#include <hdf5.h>

#include "h5.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>


namespace soil_dem::io {

namespace {

constexpr const char* kFormat = "soil_dem bed 1";
// Every history double is a length: Luding's maximum overlap, the tangential and rolling spring
// displacements, history_stride per contact in the law's role order (contact/contact_law.h).
constexpr const char* kHistoryUnits = "m (history_stride per contact, in the contact law's role order)";

using h5::Id;

// A bed on the common HDF5 layer, plus the bed's one convention of its own: lists of names are
// an attribute and its `<name>_count` (an empty list is a scalar "" with count 0).
struct File : h5::File {
  explicit File(const std::string& path) : h5::File(path, "bed file") {}
  template <class T>
  void ints(hid_t g, const char* name, const std::vector<T>& v, hid_t ftype, hid_t mtype,
            const std::string& units = {}) const {
    dataset(g, name, ftype, mtype, v.size(), 0, v.data(), units);
  }
  void strings(hid_t loc, const char* name, const std::vector<std::string>& v) const {
    if (v.empty()) attr(loc, name, std::string());
    else attr(loc, name, v);
    attr(loc, std::string(name) + "_count", static_cast<long long>(v.size()));
  }
  std::vector<std::string> counted_strings(hid_t loc, const char* name) const {
    long long count = 0;
    read_attr(loc, std::string(name) + "_count", H5T_NATIVE_LLONG, &count);
    if (count == 0) return {};
    auto v = read_strings(loc, name);
    if (static_cast<long long>(v.size()) != count)
      fail(std::string("attribute '") + name + "' holds " + std::to_string(v.size()) + " names, its _count says " +
           std::to_string(count));
    return v;
  }
};

Id open_bed(const File& f) {
  {
    std::FILE* probe = std::fopen(f.path().c_str(), "rb");
    if (!probe) f.fail(std::string("cannot open bed file: ") + std::strerror(errno));
    std::fclose(probe);
  }
  if (H5Fis_hdf5(f.path().c_str()) <= 0) {
    h5::last_error();
    f.fail("not a bed file (not HDF5)");
  }
  return f.open_read();
}

void check_format(const File& f, hid_t file) {
  if (!f.has_attr(file, "format")) f.fail("not a bed file (no 'format' attribute; expected '" + std::string(kFormat) + "')");
  const std::string format = f.read_string(file, "format");
  if (format != kFormat) f.fail("not a bed file: format '" + format + "', expected '" + kFormat + "'");
}

void write_bonds(const File& f, hid_t file, const BondSet& bs) {
  Id g = f.create_group(file, "bonds");
  std::vector<ParticleIndex> i, j;
  std::vector<double> radius, rest, kn, ks, sigma, tau, twist, fn;
  std::vector<Vec3> shear, bending, normal;
  for (const Bond& b : bs.bonds) {
    i.push_back(b.i);
    j.push_back(b.j);
    radius.push_back(b.radius);
    rest.push_back(b.rest_distance);
    kn.push_back(b.kn);
    ks.push_back(b.ks);
    sigma.push_back(b.tensile_strength);
    tau.push_back(b.shear_strength);
    shear.push_back(b.shear_force);
    twist.push_back(b.twist_moment);
    bending.push_back(b.bending_moment);
    fn.push_back(b.normal_force);
    normal.push_back(b.normal);
  }
  f.ints(g, "i", i, H5T_STD_U32LE, H5T_NATIVE_UINT32, "particle index");
  f.ints(g, "j", j, H5T_STD_U32LE, H5T_NATIVE_UINT32, "particle index");
  f.doubles(g, "radius", radius, 0, "m");
  f.doubles(g, "rest_distance", rest, 0, "m");
  f.doubles(g, "kn", kn, 0, "Pa/m");
  f.doubles(g, "ks", ks, 0, "Pa/m");
  f.doubles(g, "tensile_strength", sigma, 0, "Pa");
  f.doubles(g, "shear_strength", tau, 0, "Pa");
  f.vec3s(g, "shear_force", shear, "N");
  f.doubles(g, "twist_moment", twist, 0, "N m");
  f.vec3s(g, "bending_moment", bending, "N m");
  f.doubles(g, "normal_force", fn, 0, "N");
  f.vec3s(g, "normal", normal, "1 (unit vector)");
  const long long created = bs.created, broken = bs.broken;
  f.attr(g, "created", created);
  f.attr(g, "broken", broken);
  f.attr(g, "released_energy", bs.released_energy);
  f.attr(g, "units", "created, broken: count; released_energy: J");
}

// Bonds of a bed with n particles; every value is checked, since a bond acts on two particles
// for the rest of the run.
BondSet read_bonds(const File& f, hid_t file, std::size_t n) {
  Id g = f.open_group(file, "bonds");
  // Datasets by path from the file, so every message names the group.
  const auto i = f.read_ints<ParticleIndex>(file, "bonds/i", H5T_NATIVE_UINT32);
  const auto j = f.read_ints<ParticleIndex>(file, "bonds/j", H5T_NATIVE_UINT32);
  const std::pair<const char*, std::vector<double>> scalars[] = {
      {"bonds/radius", f.read_doubles(file, "bonds/radius")},
      {"bonds/rest_distance", f.read_doubles(file, "bonds/rest_distance")},
      {"bonds/kn", f.read_doubles(file, "bonds/kn")},
      {"bonds/ks", f.read_doubles(file, "bonds/ks")},
      {"bonds/tensile_strength", f.read_doubles(file, "bonds/tensile_strength")},
      {"bonds/shear_strength", f.read_doubles(file, "bonds/shear_strength")},
      {"bonds/twist_moment", f.read_doubles(file, "bonds/twist_moment")},
      {"bonds/normal_force", f.read_doubles(file, "bonds/normal_force")}};
  const std::pair<const char*, std::vector<Vec3>> vectors[] = {
      {"bonds/shear_force", f.read_vec3s(file, "bonds/shear_force")},
      {"bonds/bending_moment", f.read_vec3s(file, "bonds/bending_moment")},
      {"bonds/normal", f.read_vec3s(file, "bonds/normal")}};
  const std::size_t nb = i.size();
  const auto length = [&](const char* name, std::size_t size) {
    if (size != nb)
      f.fail(std::string(name) + ": " + std::to_string(size) + " rows, bonds/i has " + std::to_string(nb));
  };
  length("bonds/j", j.size());
  for (const auto& [name, v] : scalars) length(name, v.size());
  for (const auto& [name, v] : vectors) length(name, v.size());
  const auto bad = [&](const char* name, std::size_t k, const std::string& what) {
    f.fail(std::string(name) + ": bond " + std::to_string(k) + " " + what);
  };
  for (std::size_t k = 0; k < nb; ++k) {
    if (i[k] >= n) bad("bonds/i", k, "refers to particle " + std::to_string(i[k]) + ", the bed has " + std::to_string(n));
    if (j[k] >= n) bad("bonds/j", k, "refers to particle " + std::to_string(j[k]) + ", the bed has " + std::to_string(n));
    if (i[k] >= j[k]) bad("bonds/j", k, "has i " + std::to_string(i[k]) + " >= j " + std::to_string(j[k]) + " (i < j required)");
  }
  for (std::size_t s = 0; s < 6; ++s)  // radius .. shear_strength: lengths, stiffnesses, strengths
    for (std::size_t k = 0; k < nb; ++k)
      if (!(std::isfinite(scalars[s].second[k]) && scalars[s].second[k] > 0))
        bad(scalars[s].first, k, "is not a finite positive value");
  for (std::size_t s = 6; s < 8; ++s)
    for (std::size_t k = 0; k < nb; ++k)
      if (!std::isfinite(scalars[s].second[k])) bad(scalars[s].first, k, "is not finite");
  for (const auto& [name, v] : vectors)
    for (std::size_t k = 0; k < nb; ++k)
      if (!v[k].allFinite()) bad(name, k, "is not finite");
  std::vector<std::pair<ParticleIndex, ParticleIndex>> pairs;
  for (std::size_t k = 0; k < nb; ++k) pairs.emplace_back(i[k], j[k]);
  std::sort(pairs.begin(), pairs.end());
  for (std::size_t k = 1; k < nb; ++k)
    if (pairs[k] == pairs[k - 1])
      f.fail("bonds/i, bonds/j: particles " + std::to_string(pairs[k].first) + " and " +
             std::to_string(pairs[k].second) + " are bonded twice");
  long long created = 0, broken = 0;
  BondSet set;
  f.read_attr(g, "created", H5T_NATIVE_LLONG, &created);
  f.read_attr(g, "broken", H5T_NATIVE_LLONG, &broken);
  f.read_attr(g, "released_energy", H5T_NATIVE_DOUBLE, &set.released_energy);
  // Intact + broken + dropped (a particle left the domain) = created.
  if (broken < 0 || created < broken + static_cast<long long>(nb))
    f.fail("bonds: attributes created " + std::to_string(created) + " and broken " + std::to_string(broken) +
           " do not fit " + std::to_string(nb) + " intact bonds (created >= intact + broken, broken >= 0)");
  if (!(std::isfinite(set.released_energy) && set.released_energy >= 0))
    f.fail("bonds: attribute released_energy is not a finite value >= 0 J");
  set.created = static_cast<long>(created);
  set.broken = static_cast<long>(broken);
  const auto& [r, d0, kn, ks, sigma, tau, twist, fn] = scalars;
  for (std::size_t k = 0; k < nb; ++k) {
    Bond b;
    b.i = i[k];
    b.j = j[k];
    b.radius = r.second[k];
    b.rest_distance = d0.second[k];
    b.kn = kn.second[k];
    b.ks = ks.second[k];
    b.tensile_strength = sigma.second[k];
    b.shear_strength = tau.second[k];
    b.twist_moment = twist.second[k];
    b.normal_force = fn.second[k];
    b.shear_force = vectors[0].second[k];
    b.bending_moment = vectors[1].second[k];
    b.normal = vectors[2].second[k];
    set.bonds.push_back(b);
  }
  return set;
}

}  // namespace

void write_bed(const BedView& bed, const std::string& path) {
  const File f(path);
  Id file = f.create();
  const ParticleState& p = bed.particles;
  const NeighborList& nl = bed.neighbors;
  const std::vector<std::string>& materials = bed.material_names;
  const std::vector<std::string>& walls = bed.wall_names;
  f.attr(file, "format", kFormat);
  f.attr(file, "scene_name", bed.scene_name);
  const double dt = bed.dt, time = bed.time;
  const long long plane = bed.plane_strain ? 1 : 0;
  f.attr(file, "dt_s", dt);
  f.attr(file, "time_s", time);
  f.attr(file, "plane_strain", plane);
  f.strings(file, "material_names", materials);

  Id g = f.create_group(file, "particles");
  f.vec3s(g, "position", p.position, "m");
  f.vec3s(g, "velocity", p.velocity, "m/s");
  f.vec3s(g, "angular_velocity", p.angular_velocity, "rad/s");
  f.vec3s(g, "force", p.force, "N");
  f.vec3s(g, "torque", p.torque, "N m");
  f.doubles(g, "radius", p.radius, 0, "m");
  f.doubles(g, "mass", p.mass, 0, "kg");
  f.doubles(g, "inv_mass", p.inv_mass, 0, "1/kg");
  f.doubles(g, "inv_inertia", p.inv_inertia, 0, "1/(kg m^2)");
  f.ints(g, "material", p.material, H5T_STD_U16LE, H5T_NATIVE_UINT16);
  // A sleeper is saved awake: the flag is a run's decision, not the bed's.
  std::vector<std::uint8_t> flags(p.flags);
  for (auto& fl : flags) fl &= static_cast<std::uint8_t>(~kAsleep);
  f.ints(g, "flags", flags, H5T_STD_U8LE, H5T_NATIVE_UINT8);
  f.ints(g, "id", p.id, H5T_STD_I64LE, H5T_NATIVE_INT64);
  std::vector<std::int32_t> clump(p.size(), -1);
  const ClumpState& cs = bed.clumps;
  for (std::size_t b = 0; b < cs.size(); ++b)
    for (std::uint32_t k = cs.member_start[b]; k < cs.member_start[b + 1]; ++k)
      clump[cs.member[k]] = static_cast<std::int32_t>(b);
  f.ints(g, "clump", clump, H5T_STD_I32LE, H5T_NATIVE_INT32);

  Id c = f.create_group(file, "contacts");
  const long long stride = nl.history_stride;
  f.attr(c, "history_stride", stride);
  f.strings(c, "wall_names", walls);
  f.ints(c, "start", nl.start, H5T_STD_U32LE, H5T_NATIVE_UINT32);
  f.ints(c, "j", nl.j, H5T_STD_U32LE, H5T_NATIVE_UINT32);
  f.doubles(c, "history", nl.history, 0, kHistoryUnits);
  f.ints(c, "wall_start", nl.wall_start, H5T_STD_U32LE, H5T_NATIVE_UINT32);
  f.ints(c, "wall", nl.wall, H5T_STD_U16LE, H5T_NATIVE_UINT16);
  f.doubles(c, "wall_history", nl.wall_history, 0, kHistoryUnits);
  f.vec3s(c, "position_at_build", nl.position_at_build, "m");

  if (cs.size() > 0) {
    Id b = f.create_group(file, "clumps");
    f.vec3s(b, "position", cs.position, "m");
    f.vec3s(b, "velocity", cs.velocity, "m/s");
    f.vec3s(b, "angular_momentum", cs.angular_momentum, "kg m^2/s");
    f.vec3s(b, "force", cs.force, "N");
    f.vec3s(b, "torque", cs.torque, "N m");
    std::vector<double> q;
    for (const auto& o : cs.orientation) q.insert(q.end(), {o.w(), o.x(), o.y(), o.z()});
    f.doubles(b, "orientation", q, 4, "1 (unit quaternion w x y z)");
    f.doubles(b, "mass", cs.mass, 0, "kg");
    f.vec3s(b, "inertia", cs.inertia, "kg m^2 (principal)");
    f.ints(b, "member_start", cs.member_start, H5T_STD_U32LE, H5T_NATIVE_UINT32);
    f.ints(b, "member", cs.member, H5T_STD_U32LE, H5T_NATIVE_UINT32);
    f.vec3s(b, "member_offset", cs.member_offset, "m (body frame)");
  }
  if (!bed.bonds.empty() || bed.bonds.broken > 0) write_bonds(f, file, bed.bonds);
  f.ok(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
  f.ok(file.close(), "H5Fclose");
}

std::vector<std::string> bed_material_names(const std::string& path) {
  const File f(path);
  Id file = open_bed(f);
  check_format(f, file);
  const auto names = f.counted_strings(file, "material_names");
  if (!f.exists(file, "particles")) f.fail("not a complete bed file: group 'particles' is missing");
  Id g = f.open_group(file, "particles");
  std::vector<bool> used(names.size(), false);
  for (MaterialId m : f.read_ints<MaterialId>(g, "material", H5T_NATIVE_UINT16)) {
    if (m >= names.size()) f.fail("particles/material: id " + std::to_string(m) + " has no name");
    used[m] = true;
  }
  std::vector<std::string> out;
  for (std::size_t k = 0; k < names.size(); ++k)
    if (used[k]) out.push_back(names[k]);
  return out;
}

BedData read_bed(const std::string& path) {
  const File f(path);
  Id file = open_bed(f);
  check_format(f, file);
  BedData bed;
  bed.scene_name = f.read_string(file, "scene_name");
  f.read_attr(file, "dt_s", H5T_NATIVE_DOUBLE, &bed.dt);
  f.read_attr(file, "time_s", H5T_NATIVE_DOUBLE, &bed.time);
  long long plane = 0;
  f.read_attr(file, "plane_strain", H5T_NATIVE_LLONG, &plane);
  bed.plane_strain = plane != 0;
  bed.material_names = f.counted_strings(file, "material_names");
  if (!f.exists(file, "particles")) f.fail("not a complete bed file: group 'particles' is missing");
  if (!f.exists(file, "contacts")) f.fail("not a complete bed file: group 'contacts' is missing");
  Id g = f.open_group(file, "particles");
  ParticleState& p = bed.particles;
  p.position = f.read_vec3s(g, "position");
  const std::size_t n = p.position.size();
  p.velocity = f.read_vec3s(g, "velocity");
  p.angular_velocity = f.read_vec3s(g, "angular_velocity");
  p.force = f.read_vec3s(g, "force");
  p.torque = f.read_vec3s(g, "torque");
  p.radius = f.read_doubles(g, "radius");
  p.mass = f.read_doubles(g, "mass");
  p.inv_mass = f.read_doubles(g, "inv_mass");
  p.inv_inertia = f.read_doubles(g, "inv_inertia");
  p.material = f.read_ints<MaterialId>(g, "material", H5T_NATIVE_UINT16);
  p.flags = f.read_ints<std::uint8_t>(g, "flags", H5T_NATIVE_UINT8);
  p.id = f.read_ints<std::int64_t>(g, "id", H5T_NATIVE_INT64);
  for (std::size_t size : {p.velocity.size(), p.angular_velocity.size(), p.force.size(), p.torque.size(),
                           p.radius.size(), p.mass.size(), p.inv_mass.size(), p.inv_inertia.size(),
                           p.material.size(), p.flags.size(), p.id.size()})
    if (size != n) f.fail("particles: datasets of different lengths");
  if (n == 0) f.fail("bed has no particles");
  for (MaterialId m : p.material)
    if (m >= bed.material_names.size()) f.fail("particles/material: id " + std::to_string(m) + " has no name");

  Id c = f.open_group(file, "contacts");
  NeighborList& nl = bed.neighbors;
  long long stride = 0;
  f.read_attr(c, "history_stride", H5T_NATIVE_LLONG, &stride);
  nl.history_stride = static_cast<int>(stride);
  bed.wall_names = f.counted_strings(c, "wall_names");
  nl.start = f.read_ints<std::uint32_t>(c, "start", H5T_NATIVE_UINT32);
  nl.j = f.read_ints<ParticleIndex>(c, "j", H5T_NATIVE_UINT32);
  nl.history = f.read_doubles(c, "history");
  nl.wall_start = f.read_ints<std::uint32_t>(c, "wall_start", H5T_NATIVE_UINT32);
  nl.wall = f.read_ints<std::uint16_t>(c, "wall", H5T_NATIVE_UINT16);
  nl.wall_history = f.read_doubles(c, "wall_history");
  nl.position_at_build = f.read_vec3s(c, "position_at_build");
  if (nl.start.size() != n + 1 || nl.wall_start.size() != n + 1 || nl.position_at_build.size() != n ||
      nl.start.back() != nl.j.size() || nl.wall_start.back() != nl.wall.size() ||
      nl.history.size() != nl.j.size() * static_cast<std::size_t>(stride) ||
      nl.wall_history.size() != nl.wall.size() * static_cast<std::size_t>(stride))
    f.fail("contacts: lists do not match the particles");
  for (ParticleIndex j : nl.j)
    if (j >= n) f.fail("contacts/j: particle index out of range");
  for (std::uint16_t w : nl.wall)
    if (w >= bed.wall_names.size()) f.fail("contacts/wall: wall index out of range");

  if (f.exists(file, "clumps")) {
    Id b = f.open_group(file, "clumps");
    ClumpState& cs = bed.clumps;
    cs.position = f.read_vec3s(b, "position");
    cs.velocity = f.read_vec3s(b, "velocity");
    cs.angular_momentum = f.read_vec3s(b, "angular_momentum");
    cs.force = f.read_vec3s(b, "force");
    cs.torque = f.read_vec3s(b, "torque");
    const auto q = f.read_doubles(b, "orientation", 4);
    for (std::size_t k = 0; k + 3 < q.size(); k += 4) cs.orientation.emplace_back(q[k], q[k + 1], q[k + 2], q[k + 3]);
    cs.mass = f.read_doubles(b, "mass");
    cs.inertia = f.read_vec3s(b, "inertia");
    cs.member_start = f.read_ints<std::uint32_t>(b, "member_start", H5T_NATIVE_UINT32);
    cs.member = f.read_ints<ParticleIndex>(b, "member", H5T_NATIVE_UINT32);
    cs.member_offset = f.read_vec3s(b, "member_offset");
    const std::size_t nb = cs.position.size();
    if (cs.velocity.size() != nb || cs.angular_momentum.size() != nb || cs.orientation.size() != nb ||
        cs.mass.size() != nb || cs.inertia.size() != nb || cs.force.size() != nb || cs.torque.size() != nb ||
        cs.member_start.size() != nb + 1 || cs.member_start.back() != cs.member.size() ||
        cs.member_offset.size() != cs.member.size())
      f.fail("clumps: datasets do not match");
    for (ParticleIndex m : cs.member)
      if (m >= n) f.fail("clumps/member: particle index out of range");
  }
  if (f.exists(file, "bonds")) {
    bed.has_bonds = true;
    bed.bonds = read_bonds(f, file, n);
  }
  return bed;
}

}  // namespace soil_dem::io
