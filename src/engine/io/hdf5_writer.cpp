#include "soil_dem/io/hdf5_writer.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/xdmf_writer.h"
#include "h5.h"

namespace soil_dem::io {

struct Hdf5FrameWriter::Impl {
  explicit Impl(const std::string& path) : hdf(path) {}
  h5::File hdf;
  scene::FrameOutput cfg;
  h5::Id file;
  h5::Id frames_group;
  h5::Id frame_count_attr;
  std::size_t wall_count = 0;
  std::vector<double> buf3;
  std::vector<double> buf1;
  std::vector<std::int64_t> buf_i64;
  std::vector<std::uint16_t> buf_u16;
  std::vector<std::uint8_t> buf_u8;
  std::unique_ptr<XdmfSidecar> sidecar;

  // Frame datasets: chunked along rows, shuffle + deflate at the configured level.
  h5::Layout layout() const { return {65536, cfg.compression, true}; }
  void dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, hsize_t rows, hsize_t cols,
               const void* data, const std::string& units) const {
    hdf.dataset(parent, name, file_type, mem_type, rows, cols, data, units, layout());
  }
  void vec3s(hid_t parent, const std::string& name, std::size_t rows, const char* units) {
    dataset(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rows, 3, buf3.data(), units);
  }
};

namespace {
// The sidecar refers to the HDF5 file by name: both lie in one folder.
std::string file_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}
}  // namespace

Hdf5FrameWriter::Hdf5FrameWriter(const scene::FrameOutput& cfg, const std::string& path,
                                 const Simulation& sim)
    : path_(path), xdmf_path_(xdmf_path_for(path)), impl_(std::make_unique<Impl>(path)) {
  Impl& m = *impl_;
  const h5::File& h = m.hdf;
  m.cfg = cfg;
  if (cfg.compression < 0 || cfg.compression > 9) {
    throw Error(path + ": frames: compression " + std::to_string(cfg.compression) + " is out of range [0, 9]");
  }
  if (cfg.compression > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
    throw Error(path + ": frames: this HDF5 library has no gzip (deflate) filter");
  }
  m.wall_count = sim.walls().size();

  // A long run's memory (docs/stability.md#memory-of-long-runs): frames are written one after
  // the other and never read back, so HDF5's caches are held to a few MiB.
  m.file = h.create(h5::Caches::streaming);

  const scene::SceneConfig& sc = sim.scene();
  const hid_t root = m.file.get();
  h.attr(root, "format", "soil_dem frames 1");
  h.attr(root, "scene_name", sc.name);
  h.attr(root, "scene_source", sc.source);
  h.attr(root, "dt_s", sim.dt());
  h.attr(root, "critical_dt_s", sim.time_step().critical);
  h.attr(root, "gravity_m_s2",
         std::vector<double>{sc.simulation.gravity.x, sc.simulation.gravity.y, sc.simulation.gravity.z});
  const auto seed = static_cast<std::uint64_t>(sc.simulation.seed);
  h.attr(root, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, &seed);
  h.attr(root, "particle_count_initial", static_cast<long long>(sim.particles().size()));
  h.attr(root, "units",
                "SI: lengths m, velocities m/s, angular velocities rad/s, forces N, time s, "
                "density kg/m^3, Young's modulus Pa; every dataset with a unit carries a 'units' "
                "attribute. Frames hold the active (not removed) particles; contact id_j < 0 is "
                "the wall -1 - id_j; wall_force is the particles' reaction on each wall in "
                "wall_names order");
  std::vector<std::string> names;
  std::vector<double> density, youngs, poisson;
  for (const auto& mat : sc.materials) {
    names.push_back(mat.name);
    density.push_back(mat.density);
    youngs.push_back(mat.youngs_modulus);
    poisson.push_back(mat.poisson_ratio);
  }
  h.attr(root, "material_names", names);
  h.attr(root, "material_density_kg_m3", density);
  h.attr(root, "material_youngs_modulus_Pa", youngs);
  h.attr(root, "material_poisson_ratio", poisson);
  std::vector<std::string> walls;
  for (const Wall& w : sim.walls()) walls.push_back(w.name);
  h.attr(root, "wall_names", walls);
  h.attr(root, "frame_interval_s", cfg.interval);
  h.attr(root, "compression", static_cast<long long>(cfg.compression));
  h.attr(root, "contacts", cfg.contacts ? 1LL : 0LL);

  m.frames_group = h.create_group(root, "frames");
  m.frame_count_attr = h.counter(m.frames_group, "frame_count");
  h.ok(H5Fflush(m.file, H5F_SCOPE_GLOBAL), "H5Fflush");
  m.sidecar = std::make_unique<XdmfSidecar>(xdmf_path_, file_name(path_));
}

Hdf5FrameWriter::Hdf5FrameWriter(const scene::FrameOutput& cfg, const std::string& path, const Simulation& sim,
                                 long frames)
    : path_(path), xdmf_path_(xdmf_path_for(path)), frames_(frames), impl_(std::make_unique<Impl>(path)) {
  Impl& m = *impl_;
  const h5::File& h = m.hdf;
  m.cfg = cfg;
  m.wall_count = sim.walls().size();
  m.file = h.open_write(h5::Caches::streaming);
  m.frames_group = h.open_group(m.file, "frames");
  long long stored = 0;
  h.read_attr(m.frames_group, "frame_count", H5T_NATIVE_LLONG, &stored);
  if (stored < frames)
    h.fail("cannot resume: the checkpoint has " + std::to_string(frames) + " frames, the file " +
           std::to_string(stored));
  char name[32];
  for (long long k = frames; k < stored; ++k) {
    std::snprintf(name, sizeof name, "%06lld", k);
    if (h.exists(m.frames_group, name)) h.ok(H5Ldelete(m.frames_group, name, H5P_DEFAULT), "H5Ldelete", name);
  }
  m.frame_count_attr = h.counter(m.frames_group, "frame_count", frames);
  std::vector<XdmfFrame> kept;
  for (long k = 0; k < frames; ++k) {
    std::snprintf(name, sizeof name, "%06ld", k);
    h5::Id g = h.open_group(m.frames_group, name);
    double time_s = 0;
    h.read_attr(g, "time_s", H5T_NATIVE_DOUBLE, &time_s);
    kept.push_back({"/frames/" + std::string(name), time_s, h.rows(g, "position", 3)});
  }
  h.ok(H5Fflush(m.file, H5F_SCOPE_GLOBAL), "H5Fflush");
  m.sidecar = std::make_unique<XdmfSidecar>(xdmf_path_, file_name(path_), kept);
}

Hdf5FrameWriter::~Hdf5FrameWriter() {
  try {
    close();
  } catch (...) {
    // a destructor must not throw; the last flushed frame is on disk
  }
}

std::int64_t Hdf5FrameWriter::file_id() const { return impl_ ? impl_->file.get() : -1; }

void Hdf5FrameWriter::close() {
  if (!impl_ || !impl_->file.valid()) return;
  Impl& m = *impl_;
  m.sidecar.reset();
  m.frame_count_attr.close();
  m.frames_group.close();
  m.hdf.ok(m.file.close(), "H5Fclose");
}

void Hdf5FrameWriter::write(const Simulation& sim) { write(sim, sim.time(), sim.step_count()); }

void Hdf5FrameWriter::write(const Simulation& sim, double time_s, long step) {
  Impl& m = *impl_;
  if (!m.file.valid()) throw Error(path_ + ": frames file is closed");
  const ParticleState& s = sim.particles();
  if (sim.walls().size() != m.wall_count) {
    throw Error(path_ + ": the number of walls changed during the run");
  }

  std::vector<std::size_t> active;
  active.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.active(i)) active.push_back(i);
  const std::size_t n = active.size();

  char name[32];
  std::snprintf(name, sizeof name, "%06ld", frames_);
  {
    h5::Id g = m.hdf.create_group(m.frames_group, name);
    m.hdf.attr(g, "time_s", time_s);
    m.hdf.attr(g, "step", static_cast<long long>(step));

    auto gather3 = [&](const std::vector<Vec3>& v) {
      m.buf3.resize(3 * n);
      for (std::size_t k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = v[active[k]][c];
    };
    gather3(s.position);
    m.vec3s(g, "position", n, "m");
    gather3(s.velocity);
    m.vec3s(g, "velocity", n, "m/s");
    gather3(s.angular_velocity);
    m.vec3s(g, "angular_velocity", n, "rad/s");
    gather3(s.force);
    m.vec3s(g, "force", n, "N");

    m.buf1.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf1[k] = s.radius[active[k]];
    m.dataset(g, "radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 0, m.buf1.data(), "m");
    m.buf_u16.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_u16[k] = s.material[active[k]];
    m.dataset(g, "material", H5T_STD_U16LE, H5T_NATIVE_UINT16, n, 0, m.buf_u16.data(), "1 (material index)");
    m.buf_i64.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_i64[k] = s.id[active[k]];
    m.dataset(g, "id", H5T_STD_I64LE, H5T_NATIVE_INT64, n, 0, m.buf_i64.data(), "1 (particle id)");
    m.buf_u8.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_u8[k] = s.flags[active[k]];
    m.dataset(g, "flags", H5T_STD_U8LE, H5T_NATIVE_UINT8, n, 0, m.buf_u8.data(), "1 (bit flags, state/particle_state.h)");

    const auto& walls = sim.walls();
    m.buf3.resize(3 * walls.size());
    for (std::size_t w = 0; w < walls.size(); ++w)
      for (int c = 0; c < 3; ++c) m.buf3[3 * w + c] = walls[w].force[c];
    m.vec3s(g, "wall_force", walls.size(), "N");

    if (m.cfg.contacts) {
      const std::vector<ContactRecord> contacts = sim.contacts();
      const std::size_t nc = contacts.size();
      h5::Id cg = m.hdf.create_group(g, "contacts");
      m.buf_i64.resize(nc);
      for (std::size_t k = 0; k < nc; ++k) m.buf_i64[k] = contacts[k].id_i;
      m.dataset(cg, "id_i", H5T_STD_I64LE, H5T_NATIVE_INT64, nc, 0, m.buf_i64.data(), "1 (particle id)");
      for (std::size_t k = 0; k < nc; ++k) m.buf_i64[k] = contacts[k].id_j;
      m.dataset(cg, "id_j", H5T_STD_I64LE, H5T_NATIVE_INT64, nc, 0, m.buf_i64.data(), "1 (particle id; < 0: wall -1 - id_j)");
      m.buf3.resize(3 * nc);
      for (std::size_t k = 0; k < nc; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = contacts[k].point[c];
      m.vec3s(cg, "point", nc, "m");
      for (std::size_t k = 0; k < nc; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = contacts[k].force_i[c];
      m.vec3s(cg, "force", nc, "N");
      m.buf1.resize(nc);
      for (std::size_t k = 0; k < nc; ++k) m.buf1[k] = contacts[k].overlap;
      m.dataset(cg, "overlap", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nc, 0, m.buf1.data(), "m");
      m.hdf.ok(cg.close(), "H5Gclose", std::string(name) + "/contacts");
    }
    m.hdf.ok(g.close(), "H5Gclose", name);
  }
  // The frame group is complete: count it, then flush.
  const std::int64_t count = frames_ + 1;
  m.hdf.set_counter(m.frame_count_attr, count, "frames/frame_count");
  m.hdf.ok(H5Fflush(m.file, H5F_SCOPE_GLOBAL), "H5Fflush", "frame " + std::string(name));
  frames_ = count;
  m.sidecar->append({"/frames/" + std::string(name), time_s, n});
}

}  // namespace soil_dem::io
